<robot name="rules">
  <link name="base<1>"/>
  <link name="arm"/>
  <!-- a -- b -->
  <joint name="j" type="revolute">
    <parent link="base&lt;1&gt;"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
    
  </joint>
</robot>
