# The bad-input corpus: for each file, the field its error line must name (null: the file
# itself is at fault, no field) and a piece of the message. Read by tests/integration/test_bad_input_cli.py.
alias_bomb.yaml:
  field: null
  message: alias bomb
bad_yaw_convention.yaml:
  field: controller.params.yaw_convention
  message: is not one of
bool_for_number.yaml:
  field: references.phi.value
  message: must be a number
btsmc_beta_out_of_range.yaml:
  field: controller.params.beta
  message: <= 0.5
btsmc_beta_zero.yaml:
  field: controller.params.beta.theta
  message: '> 0'
btsmc_finite_time_condition.yaml:
  field: controller.params
  message: 2*beta*a - lambda must be > 0
btsmc_lambda_string.yaml:
  field: controller.params.lambda
  message: must be a number (all channels) or a mapping of channels
btsmc_mu_negative.yaml:
  field: controller.params.mu
  message: '> 0'
btsmc_pid_param.yaml:
  field: controller.params.kp
  message: unknown key
btsmc_rbf_nodes_fraction.yaml:
  field: controller.params.rbf_nodes
  message: whole number
btsmc_unknown_switching.yaml:
  field: controller.params.switching
  message: is not one of
complex_key.yaml:
  field: null
  message: plain string
control_period_not_multiple.yaml:
  field: control_period
  message: whole multiple
control_period_shorter.yaml:
  field: control_period
  message: whole multiple
custom_tag.yaml:
  field: duration
  message: unsupported YAML tag
deep_nesting.yaml:
  field: description
  message: nested
directory.yaml:
  field: null
  message: directory
disturbance_after_end.yaml:
  field: disturbances[0].start
  message: after the run ends
disturbance_end_before_start.yaml:
  field: disturbances[0].end
  message: must come after start
duplicate_key.yaml:
  field: duration
  message: duplicate key
duplicate_nested_key.yaml:
  field: references.phi.value
  message: duplicate key
empty.yaml:
  field: null
  message: empty
float_seed.yaml:
  field: seed
  message: whole number
huge_integer.yaml:
  field: duration
  message: duration
inf_duration.yaml:
  field: duration
  message: finite
latin1_bytes.yaml:
  field: null
  message: not UTF-8
list_for_mapping.yaml:
  field: controller
  message: must be a mapping
list_for_params.yaml:
  field: controller.params
  message: must be a mapping
log_compression_unknown.yaml:
  field: log.compression
  message: is not one of
log_dir_is_file.yaml:
  field: log.dir
  message: not a directory
log_dir_under_file.yaml:
  field: log.dir
  message: is not a directory
log_rate_too_fast.yaml:
  field: log.rate
  message: faster than the control rate
mapping_for_list.yaml:
  field: disturbances
  message: must be a list
merge_key.yaml:
  field: references.phi
  message: merge keys
missing_controller_type.yaml:
  field: controller.type
  message: missing required key
missing_duration.yaml:
  field: duration
  message: missing required key
missing_reference.yaml:
  field: references.z
  message: missing required key
missing_reference_type.yaml:
  field: references.phi.type
  message: missing required key 'type'
missing_version.yaml:
  field: version
  message: missing required key
model_is_directory.yaml:
  field: model
  message: not a file
model_missing.yaml:
  field: model
  message: does not exist
model_not_a_quadrotor.yaml:
  field: model
  message: model
model_rejected.yaml:
  field: model
  message: MuJoCo rejects
name_absolute_path.yaml:
  field: name
  message: letters, digits
name_empty.yaml:
  field: name
  message: letters, digits
name_path_escape.yaml:
  field: name
  message: letters, digits
nan_value.yaml:
  field: references.phi.value
  message: finite
negative_controller_gain.yaml:
  field: controller.params.kp
  message: '>= 0'
negative_duration.yaml:
  field: duration
  message: must be > 0
negative_noise_std.yaml:
  field: disturbances[0].std
  message: '>= 0'
negative_seed.yaml:
  field: seed
  message: '>= 0'
negative_start.yaml:
  field: references.phi.start
  message: '>= 0'
not_mapping.yaml:
  field: null
  message: must be a mapping
not_yaml.yaml:
  field: null
  message: not valid YAML
nul_byte.yaml:
  field: null
  message: not valid YAML
null_for_number.yaml:
  field: duration
  message: must be a number
number_for_disturbance.yaml:
  field: disturbances[0]
  message: must be a mapping
number_for_name.yaml:
  field: name
  message: must be a string
overflow_duration.yaml:
  field: duration
  message: finite
pulse_without_end.yaml:
  field: disturbances[0].end
  message: missing required key
python_name_tag.yaml:
  field: references.phi.value
  message: unsupported YAML tag
python_object_tag.yaml:
  field: name
  message: unsupported YAML tag
quoted_number.yaml:
  field: timestep
  message: must be a number
scalar_document.yaml:
  field: null
  message: must be a mapping
string_controller_gain.yaml:
  field: controller.params.ki.phi
  message: must be a number
string_for_mapping.yaml:
  field: references.phi
  message: must be a mapping
string_for_number.yaml:
  field: duration
  message: must be a number
tab_indent.yaml:
  field: null
  message: not valid YAML
timestep_longer_than_run.yaml:
  field: timestep
  message: longer than the run
too_many_steps.yaml:
  field: timestep
  message: over the limit
two_documents.yaml:
  field: null
  message: single document
unknown_controller.yaml:
  field: controller.type
  message: is not one of
unknown_controller_param.yaml:
  field: controller.params.kq
  message: unknown key
unknown_disturbance_channel.yaml:
  field: disturbances[0].channel
  message: is not one of
unknown_nested_key.yaml:
  field: references.phi.strat
  message: unknown key
unknown_param_channel.yaml:
  field: controller.params.kd.roll
  message: unknown key
unknown_plant.yaml:
  field: plant
  message: is not one of
unknown_reference_type.yaml:
  field: references.phi.type
  message: unknown reference type 'sin'
unknown_top_key.yaml:
  field: duraton
  message: unknown key
utf16.yaml:
  field: null
  message: not UTF-8
very_deep_nesting.yaml:
  field: null
  message: nested
very_large.yaml:
  field: null
  message: limit
wrong_version.yaml:
  field: version
  message: is not one of
yaml11_exponent_typo.yaml:
  field: timestep
  message: must be a number
zero_timestep.yaml:
  field: timestep
  message: must be > 0
typo_duration.yaml:
  field: duraton
  message: "'duraton' (line 4) is not a key; did you mean 'duration', which is missing?"
attitude_in_degrees.yaml:
  field: references.phi.value
  message: "10 rad (573°): angles are in radians"
initial_angle_in_degrees.yaml:
  field: initial_state.theta
  message: "30 rad (1719°): angles are in radians"
typo_optional_key.yaml:
  field: timestap
  message: "unknown key 'timestap' (not part of the format; did you mean 'timestep'?)"
typo_disturbance_key.yaml:
  field: disturbances[0].magnitud
  message: "'magnitud' (line 14) is not a key; did you mean 'magnitude', which is missing?"
position_with_phi.yaml:
  field: references.phi
  message: not allowed with references.position
position_unknown_path.yaml:
  field: references.position.type
  message: unknown path type 'spiral'
position_times_not_increasing.yaml:
  field: references.position
  message: times must increase
position_controller_without_path.yaml:
  field: position_controller
  message: needs references.position
sensors_negative_noise.yaml:
  field: sensors.imu.gyro_noise_density
  message: '>= 0'
sensors_rate_above_control.yaml:
  field: sensors.imu.rate
  message: faster than the control rate
sensors_latency_fraction.yaml:
  field: sensors.latency
  message: whole multiple of the time step
estimator_needs_imu.yaml:
  field: sensors.imu
  message: needs the gyro and accelerometer
estimator_needs_heading.yaml:
  field: sensors.heading
  message: needs yaw
estimator_without_sensors.yaml:
  field: estimator.type
  message: needs sensors
ekf_needs_imu.yaml:
  field: sensors.imu
  message: the ekf estimator needs the gyro and accelerometer
ekf_zero_noise.yaml:
  field: estimator.heading_noise
  message: needs a noise > 0
ekf_negative_noise.yaml:
  field: estimator.gyro_noise
  message: '> 0'
ekf_key_under_complementary.yaml:
  field: estimator.heading_noise
  message: is read only by the ekf estimator
sensors_with_position_path.yaml:
  field: sensors
  message: not flown under a position path yet
wind_gust_after_end.yaml:
  field: wind.gusts[0].start
  message: after the run ends
wind_gust_negative_duration.yaml:
  field: wind.gusts[0].duration
  message: must be > 0
wind_intensity_and_sigma.yaml:
  field: wind.turbulence
  message: give exactly one of
wind_mean_two_components.yaml:
  field: wind.mean
  message: at least 3 items
wind_negative_sigma.yaml:
  field: wind.turbulence.sigma[1]
  message: must be >= 0
wind_unknown_intensity.yaml:
  field: wind.turbulence.intensity
  message: is not one of
wind_unknown_model.yaml:
  field: wind.turbulence.model
  message: is not one of
integrator_unknown.yaml:
  field: integrator
  message: is not one of
integrator_euler_on_mujoco.yaml:
  field: integrator
  message: MuJoCo's Euler is semi-implicit
integrator_implicitfast_on_analytic.yaml:
  field: integrator
  message: not an integrator of the analytic plant
