"""Kinecorr's trainer: rsl-rl PPO on the remote imitation task, its pinned evaluation, sweeps and
shipping. Library modules: `config` (the train config), `runner` (env, runner, checkpoints, a
training run), `evaluate` (the pinned evaluation), `curves`, `draw`; the others are the commands
(`kinecorr-train`, `kinecorr-play`, `kinecorr-sweep`, `kinecorr-ship`, `kinecorr-curves`,
`kinecorr-reference-check`, each also `python -m kinecorr_training.<name>`).
"""
