# Settings of the model-based references (crane_rl.control.model_settings): LQR/MPC stage-cost
# weights, the Kalman filter's design noise, the MPC horizon; the ship's wave predictor.
ship:
  weights: {sway: 1.0, tracking: 3.0, accel: 3.0, velocity: 0.0, sway_ref_deg: 1.0}
  noise: {angle_sd_deg: 0.1, accel_sd: 0.002, disturbance_sd: 0.002}
  mpc: {horizon_s: 6.0, knots: 20}
  wave_predictor_file: wave_predictor.json
tower:
  weights: {sway: 1.0, tracking: 0.3, accel: 1.0, velocity: 0.0, sway_ref_deg: 1.0}
  noise: {angle_sd_deg: 0.1, accel_sd: 0.002, disturbance_sd: 0.002}
  mpc: {horizon_s: 1.0, knots: 10}
