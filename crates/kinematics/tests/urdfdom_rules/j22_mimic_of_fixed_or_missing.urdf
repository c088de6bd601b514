<robot name="rules">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j" type="fixed">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    
    
  </joint>
  <link name="finger"/>
  <link name="thumb"/>
  <joint name="k" type="revolute">
    <parent link="arm"/>
    <child link="finger"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
    <mimic joint="j" multiplier="2"/>
  </joint>
  <joint name="m" type="revolute">
    <parent link="arm"/>
    <child link="thumb"/>
    <limit lower="-1" upper="1" effort="10" velocity="2"/>
    <mimic joint="nobody"/>
  </joint>
</robot>
