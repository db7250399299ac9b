<mujoco><worldbody><body name="a"><geom type="mesh" mesh="nosuch"/></body></worldbody></mujoco>
