# rl-zoo3 hyperparameters for the hypergym environments (PPO).
#   python -m rl_zoo3.train --algo ppo --env hypergym/ReentryPitch-v0 --gym-packages hypergym \
#       --conf-file hyperparams/ppo.yml
# A starting point, not tuned. The observation components span 1e-2 (deg) to 30 (Mach) and the
# per-step reward is small (-(x'Qx + u'Ru) dt), hence VecNormalize of observations and rewards.
# gamma = 0.99 at dt = 0.1 s is a 10 s horizon, about one or two short periods.

hypergym/ReentryPitch-v0:
  n_envs: 8
  n_timesteps: !!float 2e6
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 1024
  batch_size: 256
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: !!float 3e-4
  clip_range: 0.2
  policy_kwargs: "dict(log_std_init=-1.0, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
