<!-- helper for model_not_a_quadrotor.yaml: valid MJCF, but no quadrotor in it -->
<mujoco><worldbody><body name='ball'><freejoint/><geom type='sphere' size='0.1'/></body></worldbody></mujoco>
