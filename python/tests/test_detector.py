"""The VLM from Python: embeddings, scores of an env's views, and bad input."""

import numpy as np
import pytest

import lcagent

ON_TOP = "The red object is on top of the blue object"


@pytest.fixture(scope="module")
def detector():
    return lcagent.Detector()


@pytest.fixture(scope="module")
def stacked():
    """The views after an expert stack of red on blue (the annotator says it holds)."""
    env = lcagent.StackEnv()
    obs, _ = env.reset(seed=2)
    env.step(obs["state"][0:2])
    obs, reward, terminated, _, info = env.step(obs["state"][6:8])
    assert terminated and ON_TOP in info["captions"]
    return obs


def test_embeddings_are_unit_vectors(detector, stacked):
    e = detector.embed_images(stacked)
    assert e.shape == (1, detector.embed_dim) and e.dtype == np.float32
    assert np.linalg.norm(e, axis=1) == pytest.approx(1.0, abs=1e-5)
    t = detector.embed_texts(lcagent.all_captions)
    assert t.shape == (len(lcagent.all_captions), detector.embed_dim)


def test_a_stack_is_detected_and_scores_match_the_embeddings(detector, stacked):
    s = detector.scores(stacked, lcagent.all_captions)
    assert s.shape == (1, len(lcagent.all_captions))
    assert detector.detect(stacked, [ON_TOP])[0, 0]
    e, t = detector.embed_images(stacked), detector.embed_texts(lcagent.all_captions)
    assert s == pytest.approx(e @ t.T, abs=1e-5)


def test_a_batch_and_a_non_contiguous_batch_score_the_same(detector, stacked):
    batch = np.stack([stacked["front_left"], stacked["front_right"]])[None]  # [1, 2, 128, 128, 3]
    twice = np.concatenate([batch, batch])
    strided = np.concatenate([twice, twice], axis=0)[::2]
    assert not strided.flags.c_contiguous
    a = detector.scores(twice, [ON_TOP])
    assert a.shape == (2, 1) and a[0, 0] == pytest.approx(a[1, 0], abs=1e-6)
    assert detector.scores(strided, [ON_TOP]) == pytest.approx(a, abs=1e-6)


def test_bad_images_are_refused_naming_the_expected_shape(detector):
    with pytest.raises(TypeError, match=r"uint8 \[B, 2, 128, 128, 3\].*float64"):
        detector.scores(np.zeros((1, 2, 128, 128, 3)), [ON_TOP])
    with pytest.raises(ValueError, match=r"uint8 \[B, 2, 128, 128, 3\].*\(1, 2, 64, 64, 3\)"):
        detector.scores(np.zeros((1, 2, 64, 64, 3), np.uint8), [ON_TOP])
    with pytest.raises(ValueError, match="camera views"):
        detector.scores({"state": np.zeros(15, np.float32)}, [ON_TOP])


def test_a_caption_outside_the_vocabulary_is_the_libraries_error(detector):
    with pytest.raises(lcagent.Error):
        detector.embed_texts(["The purple zeppelin is on top of the moon"])


def test_a_shipped_model_loads_by_name_and_reads_the_stack(stacked):
    holders = lcagent.Detector("holders")
    assert holders.detect(stacked, [ON_TOP])[0, 0]
    # Other weights than the embedded model's: other scores for the same views.
    assert not np.allclose(holders.scores(stacked, [ON_TOP]), lcagent.Detector("embedded").scores(stacked, [ON_TOP]))
