"""The env with the Gymnasium ecosystem: gymnasium's own env checker, its standard wrappers on
the single and the vector env, and rgb_array frames that stack into a video's array."""

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

import kinecorr_client  # noqa: F401  (registers the env)


def test_gymnasiums_env_checker_passes(kinecorr_bin, monkeypatch):
    monkeypatch.setenv("KINECORR_BIN", kinecorr_bin)
    env = gym.make("kinecorr/H1Imitation-v0")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the checker warns about unbounded Box observations
            # The render check builds every advertised mode; "human" refuses to start headless
            # by design (tested in test_server.py), so rgb_array is checked below instead.
            check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


def test_standard_wrappers_on_the_single_and_the_vector_env(kinecorr_bin, monkeypatch):
    monkeypatch.setenv("KINECORR_BIN", kinecorr_bin)
    from gymnasium.wrappers import NormalizeObservation, RecordEpisodeStatistics

    env = RecordEpisodeStatistics(NormalizeObservation(gym.make("kinecorr/H1Imitation-v0", render_mode="rgb_array")))
    try:
        obs, _ = env.reset(seed=3)
        episodes, frames, steps = [], [], 0
        while len(episodes) < 2:
            obs, _, term, trunc, info = env.step(np.zeros(env.action_space.shape, np.float32))
            steps += 1
            if len(frames) < 5:
                frames.append(env.render())
            if term or trunc:
                episodes.append(info["episode"])
                obs, _ = env.reset()
        # RecordEpisodeStatistics counted the steps of both episodes; the observations it passed
        # were normalised by the running statistics (mean near 0 after this many steps).
        assert sum(int(e["l"]) for e in episodes) <= steps and all(e["l"] > 1 for e in episodes)
        assert abs(float(np.mean(obs))) < 3.0
        video = np.stack(frames)
        assert video.ndim == 4 and video.shape[-1] == 3 and video.dtype == np.uint8
    finally:
        env.close()

    # gymnasium's vector observation wrappers (NormalizeObservation among them) accept only
    # NEXT_STEP or DISABLED autoreset; this vector env resets in the same step (docs/protocol.md).
    from gymnasium.wrappers.vector import RecordEpisodeStatistics as VecStats

    vec = VecStats(gym.make_vec("kinecorr/H1Imitation-v0", num_envs=4, vectorization_mode="vector_entry_point"))
    try:
        obs, _ = vec.reset(seed=5)
        assert obs.shape == (4, *vec.single_observation_space.shape)
        done_episodes = 0
        for _ in range(200):
            obs, _, term, trunc, info = vec.step(np.zeros((4, *vec.single_action_space.shape), np.float32))
            if "episode" in info:
                done_episodes += int(info["_episode"].sum())
                assert (info["episode"]["l"][info["_episode"]] > 1).all()
        assert done_episodes >= 4, done_episodes
    finally:
        vec.close()


def test_next_step_autoreset_serves_gymnasiums_vector_observation_wrappers(kinecorr_bin, monkeypatch):
    monkeypatch.setenv("KINECORR_BIN", kinecorr_bin)
    from gymnasium.wrappers.vector import NormalizeObservation

    next_step = gym.vector.AutoresetMode.NEXT_STEP
    vec = gym.make_vec(
        "kinecorr/H1Imitation-v0", num_envs=2, vectorization_mode="vector_entry_point", autoreset_mode=next_step, task_overrides="episode_length_s = 0.1\n"
    )
    try:
        assert vec.metadata["autoreset_mode"] == next_step
        vec.reset(seed=1)
        zeros = np.zeros((2, 19), np.float32)
        for _ in range(4):
            _, reward, terminated, truncated, _ = vec.step(zeros)
            assert not (terminated | truncated).any() and (reward > 0).all()
        # The fifth step (0.1 s) ends both episodes: the observation is the final one.
        final, _, _, truncated, _ = vec.step(zeros)
        assert truncated.all()
        # The next step resets them: reward 0, not done, and the server's envs are at step 0 of
        # a new episode, the state the returned observation shows.
        obs, reward, terminated, truncated, _ = vec.step(zeros)
        assert (reward == 0).all() and not (terminated | truncated).any() and not np.array_equal(obs, final)
        assert vec.unwrapped.inspect()["steps"].tolist() == [0, 0]
        _, reward, _, _, _ = vec.step(zeros)
        assert (reward > 0).all()
    finally:
        vec.close()
    # gymnasium's vector observation wrappers refuse SAME_STEP and take NEXT_STEP.
    wrapped = NormalizeObservation(
        gym.make_vec(
            "kinecorr/H1Imitation-v0", num_envs=2, vectorization_mode="vector_entry_point", autoreset_mode=next_step, task_overrides="episode_length_s = 0.1\n"
        )
    )
    try:
        wrapped.reset(seed=2)
        for _ in range(12):
            obs, *_ = wrapped.step(np.zeros((2, 19), np.float32))
        assert np.isfinite(obs).all() and abs(float(obs.mean())) < 3.0
    finally:
        wrapped.close()


def test_record_video_writes_the_rendered_episodes(tmp_path, kinecorr_bin, monkeypatch):
    monkeypatch.setenv("KINECORR_BIN", kinecorr_bin)
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(
        gym.make("kinecorr/H1Imitation-v0", render_mode="rgb_array", task_overrides="episode_length_s = 0.2\n"),
        str(tmp_path),
        episode_trigger=lambda k: True,
        disable_logger=True,
    )
    try:
        for seed in (0, 1):
            env.reset(seed=seed)
            done = False
            while not done:
                _, _, terminated, truncated, _ = env.step(np.zeros(19, np.float32))
                done = terminated or truncated
    finally:
        env.close()
    videos = sorted(tmp_path.glob("*.mp4"))
    assert [v.name for v in videos] == ["rl-video-episode-0.mp4", "rl-video-episode-1.mp4"]
    assert all(v.stat().st_size > 1000 for v in videos)
