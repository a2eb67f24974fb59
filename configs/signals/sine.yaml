# yaml-language-server: $schema=../schema/signal.schema.json
# A sine position record for `frictionlab estimate`: y = A sin(2π f t) + offset, its analytic
# derivative A 2π f cos(2π f t) is the ground truth. Noise-free: what is left is each estimator's
# own discretisation error and lag (finite difference: half a sample late, error ≈ Ts/2 · |y''|).
#   frictionlab estimate configs/signals/sine.yaml -e finite-difference -e adaptive:gamma=1000,k=50
name: sine
description: 1 m, 0.5 Hz sine sampled at 1 ms, noise-free
kind: sine
amplitude: 1.0          # A [m]
frequency: 0.5          # f [Hz]: peak velocity 3.14 m/s, peak y'' 9.87 m/s²
phase: 0.0              # φ [rad]
offset: 0.0             # [m]
sample_time: 0.001      # Ts [s], the paper example's 1 ms
duration: 20.0          # [s]: 10 periods; the first 10 % (2 s) is skipped as transient
noise:
  std: 0.0              # [m]; 0.01 is the paper's noisy case (docs/model.md §5)
  seed: 1               # numpy PCG64 seed, one draw per sample
