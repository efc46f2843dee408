"""Reading a scene file (issue 19, class 2): only regular files, a bounded read, YAML 1.2 exactly.

* anything that is not a regular file (a device, a FIFO, a socket, a folder; also behind a
  symlink) is refused before a byte is read, and never blocks;
* explicit tags are the YAML 1.2 core schema's (str, int, float, bool, null, map, seq) and a
  tagged scalar that is not of its kind is refused, naming the line;
* plain scalars resolve as YAML 1.2 says: ``012`` is 12, ``1:30``, ``3_0``, ``yes`` and dates
  are strings (so a number key refuses them, naming the key);
* a key written twice is refused (YAML and JSON), an integer beyond any finite number too;

each as one line, an :class:`InvalidInputError` (exit 2 on the command line).
"""
import copy
import json
import os
import socket
import subprocess
import sys
import threading

import pytest
import yaml

import biogrowth as bg
from biogrowth.scene import load_scene

from test_fuzz import BASE


def one_line(err):
    text = str(err)
    assert "\n" not in text and text, text
    return text


def refused(source, *fragments):
    with pytest.raises(bg.InvalidInputError) as info:
        load_scene(source)
    text = one_line(info.value)
    for fragment in fragments:
        assert fragment in text, text
    return text


def scene_text(**replace):
    """BASE as YAML, with ``key: value`` lines replaced (``replace`` maps a line's start to its new text)."""
    text = yaml.safe_dump(copy.deepcopy(BASE), sort_keys=False)
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


# ---------------------------------------------------------------------------- what is read
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_devices_are_refused_before_reading(device):
    if not os.path.exists(device):
        pytest.skip(f"no {device}")
    refused(device, "is not a regular file")


def test_a_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "scene.yaml"
    os.mkfifo(fifo)
    done = []
    worker = threading.Thread(target=lambda: done.append(pytest.raises(bg.InvalidInputError, load_scene, fifo)))
    worker.start()
    worker.join(10)
    if worker.is_alive():                        # unblock the reader, then fail
        with open(fifo, "w"):
            pass
        worker.join(10)
        pytest.fail("reading a FIFO blocked")
    assert "is not a regular file" in str(done[0].value)


def test_a_socket_a_folder_and_a_symlink_to_a_device_are_refused(tmp_path):
    sock_path = tmp_path / "s.sock"
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind(str(sock_path))
        refused(sock_path, "is not a regular file")
    refused(tmp_path, "is a folder")
    link = tmp_path / "link.yaml"
    link.symlink_to("/dev/zero")
    refused(link, "is not a regular file")


def test_a_file_that_grows_past_the_limit_after_stat_is_still_bounded(tmp_path, monkeypatch):
    """The read itself is bounded (``st_size`` can lie: /proc files say 0, a file can grow)."""
    path = write(tmp_path, scene_text() + "#" * (bg.scene.MAX_FILE_BYTES + 10) + "\n")
    real_fstat = os.fstat

    class Small:
        def __init__(self, st):
            self._st = st

        def __getattr__(self, name):
            return 0 if name == "st_size" else getattr(self._st, name)

    monkeypatch.setattr(os, "fstat", lambda fd: Small(real_fstat(fd)))
    refused(path, f"at most {bg.scene.MAX_FILE_BYTES} bytes")


def test_the_command_line_refuses_a_device_and_a_fifo_at_once(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)
    for target in ("/dev/zero", fifo):
        proc = subprocess.run([sys.executable, "-m", "biogrowth.cli", "check", str(target)], capture_output=True,
                              text=True, timeout=60)
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "is not a regular file" in lines[0]


# ---------------------------------------------------------------------------- tags
@pytest.mark.parametrize("tagged, kind", [
    ('!!int "abc"', "int"), ('!!float "abc"', "float"), ('!!bool "maybe"', "bool"),
    ("!!int 3_0", "int"), ("!!float 1_0.5", "float"), ("!!int 1:30", "int"), ("!!bool yes", "bool"),
    ('!!null "x"', "null"), ("!!float .nan_", "float"),
])
def test_a_tagged_scalar_not_of_its_kind_is_refused_naming_the_line(tmp_path, tagged, kind):
    text = scene_text(**{"K: 30.0": f"K: {tagged}"})
    line = 1 + text.splitlines().index(next(l for l in text.splitlines() if tagged in l))
    refused(write(tmp_path, text), f"is not a valid YAML 1.2 {kind}", f"line {line}")


@pytest.mark.parametrize("tagged", [
    '!!timestamp "2001-13-45"', "!!timestamp 2001-12-14", "!!binary aGVsbG8=", "!!set {a: null}",
    "!!omap [a: 1]", "!!pairs [a: 1]", "!!python/tuple [1, 2]", "!!python/name:os.system", "!custom 3",
    "!<tag:example.com,2000:x> 3",
])
def test_tags_outside_the_core_schema_are_refused(tmp_path, tagged):
    refused(write(tmp_path, scene_text(**{"K: 30.0": f"K: {tagged}"})), "is not allowed in a scene")


def test_core_schema_tags_are_read(tmp_path):
    text = scene_text(**{"K: 30.0": "K: !!float 30", "kappa_g: 1.0": "kappa_g: !!int 0x1", "name: fuzz": "name: !!str 2001-12-14"})
    scene = load_scene(write(tmp_path, text))
    assert scene.name == "2001-12-14"
    layer = scene.to_dict()["layers"][0]
    assert layer["dissipation"]["K"] == 30.0 and layer["growth_energy"]["kappa_g"] == 1.0


# ---------------------------------------------------------------------------- YAML 1.2 plain scalars
@pytest.mark.parametrize("written, value", [
    ("012", 12), ("0o14", 12), ("0xC", 12), ("+12", 12), ("12.", 12), ("1.2e1", 12), ("1.2E+1", 12),
])
def test_numbers_read_as_yaml_1_2(tmp_path, written, value):
    scene = load_scene(write(tmp_path, scene_text(**{"nodes_per_layer: 5": f"nodes_per_layer: {written}"})))
    assert scene.run.nodes_per_layer == value


@pytest.mark.parametrize("written", ["1:30", "3_0", "0b1100", "1_000.0", "190:20:30.15", "2001-12-14", "12e",
                                     "0o19", "0x", "12_"])
def test_yaml_1_1_numbers_are_strings_and_refused_by_a_number_key(tmp_path, written):
    refused(write(tmp_path, scene_text(**{"K: 30.0": f"K: {written}"})), "layers.0.dissipation.K must be a number",
            repr(written))


@pytest.mark.parametrize("written", ["yes", "no", "on", "off", "y", "n", "Yes", "ON"])
def test_yaml_1_1_booleans_are_strings(tmp_path, written):
    refused(write(tmp_path, scene_text(**{"steady_state: false": f"steady_state: {written}"})), "run.steady_state",
            repr(written))


@pytest.mark.parametrize("written, value", [("true", True), ("True", True), ("TRUE", True), ("False", False)])
def test_yaml_1_2_booleans(tmp_path, written, value):
    scene = load_scene(write(tmp_path, scene_text(**{"steady_state: false": f"steady_state: {written}"})))
    assert scene.run.steady_state is value


def test_a_merge_key_is_an_ordinary_key_in_yaml_1_2():
    data = bg.scene._parse("a: &x {k: 1}\nb: {<<: *x}\n", "'t'", False)
    assert data == {"a": {"k": 1}, "b": {"<<": {"k": 1}}}


# ---------------------------------------------------------------------------- duplicate keys, huge numbers
def test_a_key_written_twice_is_refused_in_yaml(tmp_path):
    text = scene_text(**{"K: 30.0": "K: 30.0\n    K: 40.0"})
    refused(write(tmp_path, text), "'K' is written twice", "line")
    refused(write(tmp_path, scene_text() + "name: other\n", "top.yaml"), "'name' is written twice")


def test_a_key_written_twice_is_refused_in_json(tmp_path):
    text = json.dumps(BASE).replace('"K": 30.0', '"K": 30.0, "K": 40.0')
    refused(write(tmp_path, text, "s.json"), "'K' is written twice")


@pytest.mark.parametrize("digits", [5000, 400])
def test_an_integer_beyond_any_finite_number_is_refused(tmp_path, digits):
    big = "7" * digits
    refused(write(tmp_path, scene_text(**{"K: 30.0": f"K: {big}"})), f"{digits}-digit integer", "line")
    refused(write(tmp_path, scene_text(**{"K: 30.0": f"K: -{big}"}), "neg.yaml"), f"{digits}-digit integer")
    text = json.dumps(BASE).replace('"K": 30.0', f'"K": {big}')
    refused(write(tmp_path, text, "s.json"), f"{digits}-digit integer", "line 1")


def test_a_sweep_parameter_beyond_any_number_is_refused():
    proc = subprocess.run([sys.executable, "-m", "biogrowth.cli", "sweep", "media-hgo-kg0.001", "--param",
                           "kappa_g=" + "9" * 5000], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "5000-digit integer is beyond the range of numbers" in lines[0]


def test_a_large_but_finite_integer_is_a_number(tmp_path):
    big = "1" + "0" * 300                                  # 1e300: finite, then judged by the rule of its key
    refused(write(tmp_path, scene_text(**{"nodes_per_layer: 5": f"nodes_per_layer: {big}"})),
            "run.nodes_per_layer must be in [3, 400]")


def test_the_command_line_gives_one_line_and_exit_2_for_each(tmp_path):
    cases = [scene_text(**{"K: 30.0": 'K: !!int "abc"'}), scene_text(**{"K: 30.0": "K: " + "9" * 5000}),
             scene_text(**{"K: 30.0": "K: 30.0\n    K: 40.0"}), scene_text(**{"K: 30.0": "K: 1:30"})]
    for k, text in enumerate(cases):
        path = write(tmp_path, text, f"c{k}.yaml")
        proc = subprocess.run([sys.executable, "-m", "biogrowth.cli", "check", str(path)], capture_output=True,
                              text=True, timeout=60)
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("biogrowth: error: ") and "internal" not in lines[0]
