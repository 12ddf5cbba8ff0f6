"""deploy/: the systemd units pass `systemd-analyze verify`, and the command lines they run —
with the example configuration files' settings — start a master and a worker that find each
other and stop cleanly on SIGTERM (the unit's KillSignal).

The units are templates (deploy/*.service.in) whose ExecStart names @SLABFARM_BINARY@, which
`cmake --install` replaces by PREFIX/bin/slabfarm (cmake/SlabfarmInstallUnits.cmake; the
installed units are verified by test_install.py); verify checks that the binary exists, so the
copies verified here point at SLABFARM_BIN. Paths the
daemons write (/var/lib, /var/cache) are moved into the test's folder when they are run.
systemd-analyze is required (Debian's `systemd` package, in scripts/setup): the test fails
without it rather than skipping.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import Daemon

DEPLOY = Path(os.environ.get("SLABFARM_DEPLOY_DIR", Path(__file__).resolve().parents[2] / "deploy"))
UNITS = ["slabfarm-master.service", "slabfarm-worker.service"]
INSTALLED = "@SLABFARM_BINARY@"


def unit_copies(tmp_path: Path, slabfarm_bin: str) -> list[Path]:
    out = []
    for name in UNITS:
        text = (DEPLOY / f"{name}.in").read_text()
        assert f"ExecStart={INSTALLED} " in text, f"{name}: ExecStart does not run {INSTALLED}"
        (tmp_path / name).write_text(text.replace(INSTALLED, os.path.abspath(slabfarm_bin)))
        out.append(tmp_path / name)
    return out


def test_units_pass_systemd_analyze_verify(slabfarm_bin, tmp_path):
    tool = shutil.which("systemd-analyze")
    if tool is None:
        pytest.fail("systemd-analyze not found: install Debian's systemd package (scripts/setup lists it)",
                    pytrace=False)
    proc = subprocess.run([tool, "verify", "--man=no", *map(str, unit_copies(tmp_path, slabfarm_bin))],
                          capture_output=True, text=True, timeout=60)
    # Unknown keys and bad values are warnings with exit code 0: any output is a failure.
    assert proc.returncode == 0 and proc.stdout == "" and proc.stderr == "", proc.stdout + proc.stderr


def unit_command(name: str, conf: str, overrides: dict[str, str]) -> list[str]:
    """ExecStart's words with the unit's Environment= defaults, then the example conf's
    commented assignments (uncommented), then `overrides`, expanded as systemd does: ${VAR}
    as one word, $VAR split at spaces."""
    text = (DEPLOY / f"{name}.in").read_text()
    env: dict[str, str] = {}
    for m in re.finditer(r"^Environment=(\w+)=(.*)$", text, re.M):
        env[m.group(1)] = m.group(2)
    conf_vars = dict(re.findall(r"^#(SLABFARM_\w+)=(.*)$", (DEPLOY / conf).read_text(), re.M))
    assert conf_vars, f"{conf} shows no settings"
    unknown = set(conf_vars) - set(env)
    assert not unknown, f"{conf} sets {sorted(unknown)}, which {name} does not use"
    env.update(conf_vars)
    env.update(overrides)
    exec_start = re.search(r"^ExecStart=(.*)$", text, re.M).group(1)
    words = []
    for word in shlex.split(exec_start):
        if m := re.fullmatch(r"\$\{(\w+)\}", word):
            words.append(env[m.group(1)])
        elif m := re.fullmatch(r"\$(\w+)", word):
            words += env[m.group(1)].split()
        else:
            words.append(word)
    return words


def test_the_units_commands_with_the_example_settings_run(slabfarm_bin, tmp_path):
    master_cmd = unit_command("slabfarm-master.service", "master.conf",
                              {"SLABFARM_BIND": "tcp://127.0.0.1:0", "SLABFARM_SPOOL": str(tmp_path / "spool")})
    assert master_cmd[0] == INSTALLED and master_cmd[1] == "master", master_cmd
    master = Daemon(slabfarm_bin, *master_cmd[1:])
    try:
        endpoint = master.first_stdout_line()
        worker_cmd = unit_command("slabfarm-worker.service", "worker.conf", {"SLABFARM_MASTER": endpoint})
        worker_cmd = [w.replace("/var/cache/slabfarm", str(tmp_path / "cache")) for w in worker_cmd]
        assert worker_cmd[1] == "worker" and "--cache" in worker_cmd, worker_cmd
        worker = Daemon(slabfarm_bin, *worker_cmd[1:])
        try:
            _, joined = master.wait_for(lambda l: " joined (" in l, what="the worker joining")
            worker_id = worker_cmd[worker_cmd.index("--id") + 1] if "--id" in worker_cmd else None
            assert worker_id is None or f"worker {worker_id} joined" in joined, joined
        finally:
            assert worker.stop() == 0, worker.log()
    finally:
        assert master.stop() == 0, master.log()
