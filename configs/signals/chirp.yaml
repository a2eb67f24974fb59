# yaml-language-server: $schema=../schema/signal.schema.json
# A linear chirp for `frictionlab estimate`: y = A sin(2π (f0 t + (f1 − f0) t² / (2T))), T = duration;
# its analytic derivative A · 2π (f0 + (f1 − f0) t/T) · cos(…) is the ground truth. The frequency
# sweeps the band the paper's loop lives in (0.01 Hz reference, velocities up to ~0.2 m/s) and well
# past it, so the lag and error of each estimator are averaged over a range of frequencies.
#   frictionlab estimate configs/signals/chirp.yaml -e finite-difference -e adaptive:gamma=1000,k=100
name: chirp
description: 0.1 m linear chirp 0.05 -> 2 Hz over 60 s, 1 ms samples, noise std 1 mm
kind: chirp
amplitude: 0.1          # A [m]: peak velocity 2π·2·0.1 = 1.26 m/s at the end
f0: 0.05                # [Hz] at t = 0
f1: 2.0                 # [Hz] at t = duration
phase: 0.0              # [rad]
offset: 0.0             # [m]
sample_time: 0.001      # Ts [s], as in the paper scenarios
duration: 60.0          # T [s]; the first 10 % (6 s) is skipped as transient
noise:
  std: 0.001            # [m] 1 mm; the paper's noisy case is 0.01 m (docs/model.md §5)
  seed: 1               # numpy PCG64 seed, one draw per sample
