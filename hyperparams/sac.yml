# rl-zoo3 hyperparameters for the hypergym environments (SAC).
#   python -m rl_zoo3.train --algo sac --env hypergym/ReentryPitch-v0 --gym-packages hypergym \
#       --conf-file hyperparams/sac.yml
# A starting point, not tuned (see ppo.yml for the normalisation and the discount).

hypergym/ReentryPitch-v0:
  n_timesteps: !!float 5e5
  policy: 'MlpPolicy'
  normalize: true
  learning_rate: !!float 3e-4
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  learning_starts: 10000
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: "dict(net_arch=[256, 256])"
