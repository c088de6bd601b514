<robot name="rules">
  <link name="base"/>
  <link name="arm"/>

</robot>
