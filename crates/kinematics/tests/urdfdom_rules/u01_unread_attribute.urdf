<robot name="rules">
  <link name="base"/>
  <link name="arm"/>
  <joint name="j" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lowr="-0.5" drake:acceleration="2.5" lower="-1" upper="1" effort="10" velocity="2"/>
    <drake:rotor_inertia value="0.1"/>
  </joint>
  <gazebo reference="arm"><sensor:camera/></gazebo>
</robot>
