"""A campaign on a real two-node Ray cluster gives the same results as one local worker.

The head runs in one network namespace and the worker node in another, joined by a veth
pair (10.213.0.1/24 - 10.213.0.2/24); every process (both Ray nodes and the campaign
driver) runs inside the namespaces with ``ip netns exec``. Ray ignores
``--node-ip-address=127.0.0.1`` on this machine (it binds every interface and picks an
address by a route lookup), which is why the nodes live in namespaces where only ``lo``
and the veth exist. Needs root and ``ip netns``; skipped otherwise, except under
``TAMPBT_REQUIRE_NETNS=1`` (CI), where it must run.

Clean-up does not use ``ray stop``: the namespaces share the machine's process table, and
``ray stop`` finds Ray processes by name, machine-wide. The fixture ends exactly the
processes inside its namespaces (``ip netns pids``), then deletes the namespaces (the veth
goes with them) and the Ray temp folder.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from netns import require_netns, two_namespaces
from tampbt.evaluation.runs import DETERMINISTIC

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
HEAD_IP, WORKER_IP, PORT = "10.213.0.1", "10.213.0.2", 6390
CAMPAIGN = {"format": "tampbt-campaign/1", "scenario": "bartender", "seeds": 2,
            "strategies": ["trees"],
            "runs": [{"name": "nudge", "kinds": ["nudge"]}, {"name": "drop", "kinds": ["drop"]}]}


@pytest.fixture(scope="module")
def netns_ok() -> None:
    require_netns(None if (BIN / "ray").exists() else "needs Ray (pip install 'tampbt[ray]')")


@dataclass
class Cluster:
    head: str  # namespace names
    worker: str
    temp: Path
    token: str

    def run(self, namespace: str, *args: str, timeout: float = 240
            ) -> subprocess.CompletedProcess:
        # the cluster's own token: never ~/.ray/auth_token, which any local ray.init()
        # on this machine writes and a cluster started meanwhile would pick up
        env = {**os.environ, "PYTHONHASHSEED": "0", "RAY_USAGE_STATS_ENABLED": "0",
               "RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": self.token}
        return subprocess.run(["ip", "netns", "exec", namespace, *args], capture_output=True,
                              text=True, timeout=timeout, env=env, cwd=REPO)


@pytest.fixture(scope="module")
def cluster(netns_ok: None) -> Iterator[Cluster]:
    """A Ray head in one namespace and a worker in another (no route between them and the
    default namespace but the veth)."""
    tag = f"tbt{os.getpid() % 100000}"
    # short: Ray's unix sockets live under it (a socket path has at most 107 bytes)
    temp = Path(tempfile.mkdtemp(prefix="tbray-", dir="/tmp"))
    try:
        with two_namespaces(tag, HEAD_IP, WORKER_IP) as (head, worker):
            made = Cluster(head, worker, temp, secrets.token_hex(32))
            # no default route: Ray needs none here (it falls back to the veth's address)
            common = ["--num-cpus", "1", "--object-store-memory", str(100 * 1024 * 1024),
                      "--disable-usage-stats"]
            started = made.run(head, str(BIN / "ray"), "start", "--head", "--port", str(PORT),
                               "--node-ip-address", HEAD_IP, "--include-dashboard=false",
                               "--temp-dir", str(temp / "head"), *common, timeout=120)
            assert started.returncode == 0, started.stderr[-2000:]
            started = made.run(worker, str(BIN / "ray"), "start", "--address",
                               f"{HEAD_IP}:{PORT}", "--node-ip-address", WORKER_IP,
                               "--temp-dir", str(temp / "worker"), *common, timeout=120)
            assert started.returncode == 0, started.stderr[-2000:]
            yield made
    finally:
        shutil.rmtree(temp, ignore_errors=True)


def _records(folder: Path) -> dict[str, dict]:
    lines = (folder / "runs.jsonl").read_text().splitlines()
    return {r["id"]: r for r in map(json.loads, lines)}


def test_two_node_ray_campaign_equals_one_local_worker(cluster: Cluster,
                                                        tmp_path: Path) -> None:
    spec = tmp_path / "small.json"
    spec.write_text(json.dumps(CAMPAIGN))
    tampbt = [sys.executable, "-m", "tampbt", "campaign", str(spec)]
    # the driver runs inside the head's namespace too
    on_ray = cluster.run(cluster.head, *tampbt, "-o", str(tmp_path / "ray"),
                         "--ray", f"{HEAD_IP}:{PORT}")
    assert on_ray.returncode == 0, on_ray.stderr[-3000:]
    local = cluster.run(cluster.head, *tampbt, "-o", str(tmp_path / "local"),
                        "--workers", "1")
    assert local.returncode == 0, local.stderr[-3000:]

    ray_runs, local_runs = _records(tmp_path / "ray"), _records(tmp_path / "local")
    assert sorted(ray_runs) == sorted(local_runs) and len(ray_runs) == 4
    for job, record in ray_runs.items():
        assert record["outcome"] != "crash", record.get("reason")
        for name in DETERMINISTIC:
            assert record.get(name) == local_runs[job].get(name), (job, name)
    # the tasks really ran on both nodes, and the local runs on no Ray node
    assert {r["node"]["ray_node_ip"] for r in ray_runs.values()} == {HEAD_IP, WORKER_IP}
    assert all("ray_node_id" not in r["node"] for r in local_runs.values())
    assert len({r["node"]["ray_node_id"] for r in ray_runs.values()}) == 2
    report = json.loads((tmp_path / "ray" / "campaign.json").read_text())
    assert [r["id"] for r in report["runs"]] == [r["id"] for r in
                                                 json.loads((tmp_path / "local" /
                                                             "campaign.json").read_text())["runs"]]


def test_unreachable_ray_address_is_one_line_error(cluster: Cluster, tmp_path: Path) -> None:
    spec = tmp_path / "small.json"
    spec.write_text(json.dumps(CAMPAIGN))
    # nothing listens on this port of the worker's address
    result = cluster.run(cluster.head, sys.executable, "-m", "tampbt", "campaign", str(spec),
                         "-o", str(tmp_path / "out"), "--ray", f"{WORKER_IP}:6999", timeout=180)
    assert result.returncode != 0
    assert "Traceback" not in result.stderr, result.stderr[-3000:]
    errors = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "Ray cluster" in errors[0], result.stderr[-3000:]
    assert not (tmp_path / "out" / "runs.jsonl").exists()
