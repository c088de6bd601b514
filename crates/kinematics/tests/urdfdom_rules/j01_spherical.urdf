<robot name="rules">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j" type="spherical">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    
    
  </joint>
</robot>
