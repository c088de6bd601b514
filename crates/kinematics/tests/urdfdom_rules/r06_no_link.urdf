<robot name="rules">
</robot>
