# PPO for the hypergym RL benchmark: the hyperparameters that trained the committed policies.
# Read by controllers.rl.train (`hypergym rl-train`, benchmarks/rl_protocol.py). One block per
# family; the keys follow rl-zoo3's (n_envs, n_timesteps, then the algorithm's keywords) except
# that policy_kwargs is a mapping, the policy is the zero-offset policy of
# controllers.rl.zero_offset, the normalisation is the fixed one of controllers.rl.tasks (no
# VecNormalize), and eval_points is the number of points of the learning curve.
# Training is on 300-step task windows (controllers.rl.tasks); gamma = 0.99 is a horizon of
# 100 steps (10 s of re-entry at dt = 0.1 s, 5 s of minor circle at dt = 0.05 s), several
# short-period time constants. Not tuned by a search yet: a starting point from the issue's
# scratch runs (PPO on windows, 64-64 tanh).

reentry_pitch: &ppo
  n_envs: 8
  n_timesteps: 400000
  eval_points: 5
  n_steps: 512
  batch_size: 256
  gamma: 0.99
  gae_lambda: 0.95
  n_epochs: 10
  learning_rate: 0.0003
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs:
    log_std_init: -1.0
    net_arch: {pi: [64, 64], vf: [64, 64]}

minor_circle_long:
  <<: *ppo
  n_envs: 6
  n_timesteps: 1000000

minor_circle_lat:  # 2M: at 1M its learning curve was still falling steeply
  <<: *ppo
  n_envs: 6
  n_timesteps: 2000000

# the held-out-circle splits (trained on r_bar = 1.0 and 0.1): as their families
minor_circle_long_holdout:
  <<: *ppo
  n_envs: 4
  n_timesteps: 1000000

minor_circle_lat_holdout:
  <<: *ppo
  n_envs: 4
  n_timesteps: 1000000
