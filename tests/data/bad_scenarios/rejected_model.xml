<!-- helper for model_rejected.yaml: MuJoCo rejects this -->
<mujoco><worldbody><body><geom type='sphere' size='-1'/><joint type='nonsense'/></body></worldbody></mujoco>
