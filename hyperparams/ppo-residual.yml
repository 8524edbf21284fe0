# Residual PPO for the hypergym RL benchmark: a zero-offset PPO policy learning a correction
# added to the GMS-scheduled design's command (controllers.rl.residual). Keys as ppo.yml.
# The same PPO as ppo.yml except: a smaller initial exploration (log_std_init -2.0, a standard
# deviation of 0.14 of full deflection, against 0.37): the design already regulates, and
# large exploration noise on top of it only costs; and half the budget of plain PPO on the
# minor circle, since the learner starts from a stabilising law. Not tuned by a search.

reentry_pitch: &residual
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
    log_std_init: -2.0
    net_arch: {pi: [64, 64], vf: [64, 64]}

minor_circle_long:
  <<: *residual
  n_envs: 6
  n_timesteps: 500000

minor_circle_lat:
  <<: *residual
  n_envs: 6
  n_timesteps: 1000000

minor_circle_long_holdout:
  <<: *residual
  n_envs: 4
  n_timesteps: 500000

minor_circle_lat_holdout:
  <<: *residual
  n_envs: 4
  n_timesteps: 500000

reentry_lateral:
  <<: *residual
  n_envs: 6
  n_timesteps: 500000

minor_circle_long_thrust:
  <<: *residual
  n_envs: 6
  n_timesteps: 500000

# the lateral circles' eigenstructure design (controllers.rl.tasks.ES_FAMILY): the lateral
# block, the same env and tasks
minor_circle_lat_es:
  <<: *residual
  n_envs: 6
  n_timesteps: 1000000
