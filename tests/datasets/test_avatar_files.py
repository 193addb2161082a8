"""Files for avatar tools: the glTF binary (validated, opened by three.js) and Live Link CSV."""

import functools
import http.server
import json
import os
import shutil
import struct
import subprocess
import threading

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sklearn_headmotion.datasets import head_quaternions, write_gltf, write_live_link_csv
from sklearn_headmotion.datasets._avatar import LIVE_LINK_HEADER, live_link_timecode

from ..browser import REQUIRE_BROWSER, Chromium, find_chromium

#: The npm packages the browser test installs for itself (pinned).
NPM_PACKAGES = ("three@0.187.0", "gltf-validator@2.0.0-dev.3.10")


@pytest.fixture(scope="module")
def track():
    t = np.arange(250) / 100.0
    return np.column_stack([10 * np.sin(2 * t), 25 * np.sin(1.3 * t + 1), -8 * np.cos(3 * t)])


def read_glb(path):
    """The JSON document and binary chunk of a .glb, checked against the container format."""
    data = path.read_bytes()
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert (magic, version, length) == (b"glTF", 2, len(data))
    json_length, json_type = struct.unpack("<II", data[12:20])
    assert json_type == 0x4E4F534A and json_length % 4 == 0
    document = json.loads(data[20 : 20 + json_length])
    at = 20 + json_length
    bin_length, bin_type = struct.unpack("<II", data[at : at + 8])
    assert bin_type == 0x004E4942 and bin_length % 4 == 0
    assert at + 8 + bin_length == len(data)
    return document, data[at + 8 :]


def test_the_glb_holds_the_poses_as_rotation_keyframes(tmp_path, track):
    path = tmp_path / "head.glb"
    write_gltf(path, track, 100.0)
    document, binary = read_glb(path)
    assert document["asset"]["version"] == "2.0"
    times_view, rotations_view = document["bufferViews"]
    times = np.frombuffer(binary, "<f4", len(track), times_view["byteOffset"])
    rotations = np.frombuffer(binary, "<f4", 4 * len(track), rotations_view["byteOffset"])
    np.testing.assert_allclose(times, np.arange(len(track)) / 100.0, atol=1e-6)
    assert document["accessors"][0]["max"] == [pytest.approx((len(track) - 1) / 100.0)]
    quaternions = rotations.reshape(-1, 4).astype(float)
    np.testing.assert_allclose(np.linalg.norm(quaternions, axis=1), 1.0, atol=1e-6)
    yaw, pitch, roll = Rotation.from_quat(quaternions).as_euler("YXZ", degrees=True).T
    np.testing.assert_allclose(np.column_stack([pitch, yaw, roll]), track, atol=1e-4)
    with pytest.raises(FileExistsError):
        write_gltf(path, track, 100.0)
    with pytest.raises(ValueError, match="NaN"):
        write_gltf(tmp_path / "bad.glb", np.full((3, 3), np.nan), 100.0)
    assert not (tmp_path / "bad.glb").exists()


def test_gltf_axes_are_the_package_axes():
    # glTF: +Y up, the model faces +Z, +X is its left. A nod down is a positive
    # rotation about +X; a turn to the left about +Y; a tilt of the top of the head to
    # the right about +Z.
    half = np.sin(np.radians(10.0))
    for angles, axis in (([20.0, 0, 0], 0), ([0, 20.0, 0], 1), ([0, 0, 20.0], 2)):
        expected = np.zeros(3)
        expected[axis] = half
        np.testing.assert_allclose(head_quaternions([angles])[0, :3], expected, atol=1e-12)


@pytest.fixture(scope="module")
def npm_packages(tmp_path_factory):
    """A folder with the pinned three.js and Khronos glTF-Validator from the npm registry."""
    npm = shutil.which("npm")
    if npm is None:
        if REQUIRE_BROWSER:
            pytest.fail("npm is missing: CI installs Node.js to open the glTF in three.js")
        pytest.skip("no npm: the glTF is not opened in three.js here")
    folder = tmp_path_factory.mktemp("npm")
    result = subprocess.run(
        [npm, "install", "--no-audit", "--no-fund", "--prefix", str(folder), *NPM_PACKAGES],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if result.returncode != 0:
        message = f"npm install failed: {result.stderr[-500:]}"
        if REQUIRE_BROWSER:
            pytest.fail(message)
        pytest.skip(message)
    return folder


def test_the_khronos_validator_finds_no_error(tmp_path, track, npm_packages):
    path = tmp_path / "head.glb"
    write_gltf(path, track, 100.0)
    script = (
        "const v = require('gltf-validator'); const fs = require('fs');"
        "v.validateBytes(new Uint8Array(fs.readFileSync(process.argv[1])))"
        ".then(r => console.log(JSON.stringify(r.issues)))"
        ".catch(e => { console.error(e); process.exit(1); });"
    )
    env = {**os.environ, "NODE_PATH": str(npm_packages / "node_modules")}
    out = subprocess.run(
        ["node", "-e", script, str(path)], capture_output=True, text=True, env=env, timeout=120
    )
    assert out.returncode == 0, out.stderr
    issues = json.loads(out.stdout)
    assert issues["numErrors"] == 0, issues["messages"]
    assert issues["numWarnings"] == 0, issues["messages"]


@pytest.mark.skipif(
    find_chromium() is None and not REQUIRE_BROWSER, reason="no Chromium installed"
)
def test_three_js_opens_the_animation_with_its_duration_and_rotations(
    tmp_path, track, npm_packages
):
    site = tmp_path / "site"
    shutil.copytree(npm_packages / "node_modules", site / "node_modules")
    write_gltf(site / "head.glb", track, 100.0)
    imports = {
        "three": "./node_modules/three/build/three.module.js",
        "three/addons/": "./node_modules/three/examples/jsm/",
    }
    (site / "index.html").write_text(
        f'<!doctype html><script type="importmap">{json.dumps({"imports": imports})}</script>'
    )
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(site))
    handler.log_message = lambda *args: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    frame = 137
    try:
        with Chromium(find_chromium(), download_dir=tmp_path) as browser:
            browser.open(f"http://127.0.0.1:{server.server_address[1]}/index.html")
            result = browser.evaluate(
                f"""(async () => {{
                const THREE = await import('three');
                const {{ GLTFLoader }} = await import('three/addons/loaders/GLTFLoader.js');
                const gltf = await new GLTFLoader().loadAsync('head.glb');
                const clip = gltf.animations[0];
                const head = gltf.scene.getObjectByName('Head');
                const mixer = new THREE.AnimationMixer(gltf.scene);
                mixer.clipAction(clip).play();
                mixer.setTime({frame} / 100);
                return {{
                    duration: clip.duration, track: clip.tracks[0].name,
                    n_keys: clip.tracks[0].times.length, head: head.quaternion.toArray(),
                }};
            }})()"""
            )
    finally:
        server.shutdown()
    assert result["duration"] == pytest.approx((len(track) - 1) / 100.0, abs=1e-6)
    assert result["track"] == "Head.quaternion" and result["n_keys"] == len(track)
    expected = head_quaternions(track[frame : frame + 1])[0]
    np.testing.assert_allclose(result["head"], expected, atol=1e-5)


def test_the_live_link_face_csv(tmp_path, track):
    path = tmp_path / "take.csv"
    write_live_link_csv(path, track, 100.0)
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    assert tuple(header) == LIVE_LINK_HEADER and len(header) == 63
    rows = [line.split(",") for line in lines[1:]]
    assert len(rows) == len(track)
    assert {row[1] for row in rows} == {"61"}
    values = np.array([[float(v) for v in row[2:]] for row in rows])
    head = values[:, header.index("HeadYaw") - 2 : header.index("HeadRoll") - 1]
    np.testing.assert_allclose(np.degrees(head), track[:, [1, 0, 2]], atol=1e-4)
    others = np.delete(values, np.s_[52:55], axis=1)
    assert np.all(others == 0)
    assert rows[0][0] == "00:00:00:00.000"
    assert rows[150][0] == "00:00:01:30.000"  # 1.5 s at the 60 fps timecode
    assert live_link_timecode(3661.5, 60) == "01:01:01:30.000"
    assert live_link_timecode(0.01, 60) == "00:00:00:00.600"
