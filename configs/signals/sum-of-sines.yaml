# yaml-language-server: $schema=../schema/signal.schema.json
# A sum of sines for `frictionlab estimate`: y = Σ A_i sin(2π f_i t + φ_i) + offset, the analytic
# derivative as ground truth. The first term is the paper's reference (3 m at 0.01 Hz, Sec. 4.3); the
# others add the faster motion a real axis sees, so the lag is scored over several frequencies.
#   frictionlab estimate configs/signals/sum-of-sines.yaml -e kalman:process_noise=0.001 -e high-gain:epsilon=0.1
name: sum-of-sines
description: the paper's 3 m 0.01 Hz reference plus 0.2 Hz and 1 Hz terms, noise std 0.01 m
kind: sum-of-sines
components:
  - {amplitude: 3.0, frequency: 0.01, phase: 0.0}   # y_d of the paper [m, Hz, rad]
  - {amplitude: 0.1, frequency: 0.2, phase: 0.5}
  - {amplitude: 0.02, frequency: 1.0, phase: 1.0}
offset: 0.0             # [m]
sample_time: 0.001      # Ts [s]
duration: 100.0         # [s]: one period of the slowest term; the first 10 s are skipped
noise:
  std: 0.01             # [m] the paper's noisy case, N(0, 10⁻⁴) (docs/model.md §5)
  seed: 1
