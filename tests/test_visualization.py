"""The animated head: the convention read back from the pixels, files and bad input."""

import numpy as np
import pytest

from sklearn_headmotion.visualization import head_motion_frames, render_head_motion
from sklearn_headmotion.visualization._head import PART_NAMES, HeadRenderer

RENDERER = HeadRenderer(240)


def _centroid(angles, *parts):
    """Mean (column, row) of the pixels showing the given parts; rows grow downwards."""
    _, ids = RENDERER.render(angles, part_ids=True)
    mask = np.isin(ids, [PART_NAMES.index(p) for p in parts])
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()])


def _tilt(angles):
    """Counter-clockwise angle (degrees, on screen) of the skull's long axis from vertical."""
    _, ids = RENDERER.render(angles, part_ids=True)
    rows, cols = np.nonzero(ids == PART_NAMES.index("skull"))
    x, up = cols - cols.mean(), -(rows - rows.mean())
    cov = np.cov(np.vstack([x, up]))
    major = np.linalg.eigh(cov)[1][:, -1]
    major = major if major[1] > 0 else -major  # pointing to the top of the head
    return np.degrees(np.arctan2(-major[0], major[1]))


def test_pitch_moves_the_nose_down():
    moved = _centroid([20, 0, 0], "nose") - _centroid([0, 0, 0], "nose")
    assert moved[1] > 10 and abs(moved[0]) < 1


def test_yaw_moves_the_nose_to_the_viewers_right():
    moved = _centroid([0, 20, 0], "nose") - _centroid([0, 0, 0], "nose")
    assert moved[0] > 10 and abs(moved[1]) < 3


def test_roll_tilts_the_top_of_the_head_to_the_viewers_left():
    # Counter-clockwise on screen: the top goes to the viewer's left.
    assert abs(_tilt([0, 0, 0])) < 1
    assert _tilt([0, 0, 20]) == pytest.approx(20, abs=3)
    # The neck stays still.
    assert np.allclose(_centroid([0, 0, 20], "neck"), _centroid([0, 0, 0], "neck"), atol=1)


@pytest.mark.extra("pillow")
def test_frames_put_tracks_side_by_side_with_titles():
    track = np.zeros((5, 3))
    frames = list(head_motion_frames({"true": track, "MLP": track + [0, 20, 0]}, size=101))
    assert len(frames) == 5
    height, width, _ = frames[0].shape
    assert width == 2 * 102 and height > 102
    left, right = frames[0][:, :102], frames[0][:, 102:]
    assert not np.array_equal(left, right)


def test_mp4_with_sound_and_gif(tmp_path):
    av = pytest.importorskip("av")
    track = np.column_stack([10 * np.sin(np.linspace(0, 6, 50)), np.zeros(50), np.zeros(50)])
    audio = (0.2 * np.sin(np.arange(32000) * 0.1)).astype(np.float32)
    path = tmp_path / "nod.mp4"
    assert render_head_motion(track, path, 25, audio=audio, sr=16000, size=96) == 50
    with av.open(str(path)) as container:
        assert container.streams.video[0].frames == 50
        assert container.streams.audio[0].codec_context.sample_rate == 16000
        assert abs(container.duration / 1e6 - 2.0) < 0.1
    gif = tmp_path / "nod.gif"
    render_head_motion(track, gif, 25, size=64)
    assert gif.read_bytes()[:6] == b"GIF89a"
    assert not list(tmp_path.glob("*.partial"))


def test_bad_tracks_and_audio_are_named(tmp_path):
    pytest.importorskip("av")
    short, long = np.zeros((20, 3)), np.zeros((30, 3))
    with pytest.raises(ValueError, match="different lengths.*'true': 20.*'MLP': 30"):
        render_head_motion({"true": short, "MLP": long}, tmp_path / "x.mp4", 25)
    with pytest.raises(ValueError, match="'MLP'.*shape"):
        render_head_motion({"MLP": np.zeros((20, 2))}, tmp_path / "x.mp4", 25)
    with pytest.raises(ValueError, match="'MLP': frame 3 has NaN"):
        render_head_motion(
            {"MLP": np.where(np.arange(20)[:, None] == 3, np.nan, short)}, tmp_path / "x.mp4", 25
        )
    with pytest.raises(FileNotFoundError, match="missing.wav"):
        render_head_motion(short, tmp_path / "x.mp4", 25, audio=tmp_path / "missing.wav")
    with pytest.raises(ValueError, match="lasts 3.00 s but the motion 0.80 s"):
        render_head_motion(short, tmp_path / "x.mp4", 25, audio=np.zeros(48000), sr=16000)
    with pytest.raises(ValueError, match="GIF has no sound"):
        render_head_motion(short, tmp_path / "x.gif", 25, audio=np.zeros(12800), sr=16000)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.extra("pillow")
def test_the_jaw_opens_with_the_speech_the_same_for_every_panel():
    from sklearn_headmotion.visualization import mouth_opening

    mouth = PART_NAMES.index("mouth")
    closed = np.sum(RENDERER.render([0, 0, 0], part_ids=True)[1] == mouth)
    wide = np.sum(RENDERER.render([0, 0, 0], mouth_open=1.0, part_ids=True)[1] == mouth)
    assert wide > 2 * closed
    sr, rate = 16000, 25
    t = np.arange(2 * sr) / sr
    speech = np.where(t < 1.0, 0.0, 0.3) * np.sin(2 * np.pi * 150 * t)  # silent, then voiced
    opening = mouth_opening(speech, sr, 2 * rate, rate)
    assert opening[:rate].max() == 0 and opening[rate + 1 :].min() > 0.9
    still = np.zeros((2 * rate, 3))
    frames = list(head_motion_frames([still, still], titles=["", ""], size=64, mouth=opening))
    half = frames[0].shape[1] // 2
    np.testing.assert_array_equal(frames[-1][:, :half], frames[-1][:, half:])  # same jaw
    assert not np.array_equal(frames[0], frames[-1])  # it moved
    with pytest.raises(ValueError, match="one value per frame"):
        list(head_motion_frames(still, size=64, mouth=opening[:-1]))


def _reference_pixel(matrix, parts, x, y):
    """One pixel ray-cast the plain way, in float64: the nearest part hit and its shade."""
    from sklearn_headmotion.visualization._head import _LIGHT

    best, found = -np.inf, (-1, 1.0)
    for k, (_, centre, radii, _, moving) in enumerate(parts):
        m = matrix if moving else np.eye(3)
        radii = np.asarray(radii, dtype=float)
        # Points (x, y, z) with |m^T (p - m c) / r| = 1: a quadratic in z.
        origin = m.T @ (np.array([x, y, 0.0]) - m @ np.asarray(centre)) / radii
        direction = m.T @ np.array([0.0, 0.0, 1.0]) / radii
        a, b = direction @ direction, 2 * origin @ direction
        disc = b * b - 4 * a * (origin @ origin - 1)
        if disc < 0:
            continue
        z = (-b + np.sqrt(disc)) / (2 * a)  # the larger z: the side facing the camera
        if z > best:
            u = origin + z * direction
            normal = m @ (u / radii)
            cosine = normal @ _LIGHT / np.linalg.norm(normal)
            best, found = z, (k, 0.35 + 0.65 * np.clip(cosine, 0, 1))
    return found


@pytest.mark.parametrize("angles, mouth", [([0, 0, 0], 0.0), ([12, -25, 8], 0.6)])
def test_every_pixel_is_the_plain_ray_cast(angles, mouth):
    from sklearn_headmotion.visualization._head import (
        _BACKGROUND,
        _PARTS,
        _with_mouth,
        head_rotation,
    )

    renderer = HeadRenderer(40)
    image, ids = renderer.render(angles, mouth_open=mouth, part_ids=True)
    matrix = head_rotation(angles).as_matrix()[0]
    parts = _with_mouth(mouth)
    for row in range(40):
        for col in range(40):
            x, y = renderer._x[0, col], renderer._y[row, 0]
            k, shade = _reference_pixel(matrix, parts, float(x), float(y))
            assert ids[row, col] == k, (row, col)
            color = _BACKGROUND if k < 0 else np.asarray(_PARTS[k][3]) * shade
            # float32 shading: within one level of 255 of the float64 reference.
            assert np.all(np.abs(image[row, col] - np.floor(color)) <= 1), (row, col)
