<model name="rules"><link name="base"/></model>
