"""Two hosts on one machine for the tests: network namespaces joined by a veth pair.

Needs root and ``ip`` (iproute2). ``require_netns()`` skips a test where namespaces cannot
be made, or fails it under ``TAMPBT_REQUIRE_NETNS=1`` (CI). ``two_namespaces`` makes them,
yields their names and, whatever happens, stops every process inside each (by the ids
``ip netns pids`` gives) and deletes them.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import time
from collections.abc import Iterator

import pytest


def sh(*args: str, check: bool = True, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    """Run a command; with ``check`` a failure is an AssertionError naming it."""
    done = subprocess.run(list(args), capture_output=True, text=True, timeout=timeout)
    if check and done.returncode != 0:
        raise AssertionError(f"{' '.join(args)}: {done.stderr.strip() or done.stdout}")
    return done


def netns_missing() -> str | None:
    """Why namespaces cannot be made here, or None."""
    if os.geteuid() != 0:
        return "needs root to create network namespaces"
    if shutil.which("ip") is None:
        return "needs `ip` (iproute2)"
    probe = f"tbprobe{os.getpid()}"
    made = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True)
    if made.returncode != 0:
        return f"`ip netns add` fails here: {made.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], capture_output=True)
    return None


def require_netns(extra: str | None = None) -> None:
    """Skip (or, under TAMPBT_REQUIRE_NETNS=1, fail) unless namespaces can be made; ``extra``
    is another reason the caller found (a missing program)."""
    reason = netns_missing() or extra
    if reason is None:
        return
    if os.environ.get("TAMPBT_REQUIRE_NETNS") == "1":
        pytest.fail(f"TAMPBT_REQUIRE_NETNS=1 but {reason}")
    pytest.skip(reason)


def end_namespace(namespace: str) -> None:
    """Stop every process inside ``namespace`` (TERM, then KILL) by its id, then delete it."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        pids = sh("ip", "netns", "pids", namespace, check=False).stdout.split()
        for pid in pids:
            with contextlib.suppress(ProcessLookupError):
                os.kill(int(pid), sig)
        deadline = time.monotonic() + 8
        while pids and time.monotonic() < deadline:
            time.sleep(0.2)
            pids = sh("ip", "netns", "pids", namespace, check=False).stdout.split()
        if not pids:
            break
    sh("ip", "netns", "del", namespace, check=False)


@contextlib.contextmanager
def two_namespaces(tag: str, first_ip: str, second_ip: str) -> Iterator[tuple[str, str]]:
    """Namespaces ``{tag}a`` (``first_ip``/24) and ``{tag}b`` (``second_ip``/24) joined by a
    veth pair, loopback up, and nothing else: no route from the default namespace."""
    first, second = f"{tag}a", f"{tag}b"
    try:
        sh("ip", "netns", "add", first)
        sh("ip", "netns", "add", second)
        sh("ip", "link", "add", f"{tag}va", "type", "veth", "peer", "name", f"{tag}vb")
        for namespace, link, address in ((first, f"{tag}va", first_ip),
                                         (second, f"{tag}vb", second_ip)):
            sh("ip", "link", "set", link, "netns", namespace)
            sh("ip", "-n", namespace, "addr", "add", f"{address}/24", "dev", link)
            sh("ip", "-n", namespace, "link", "set", "lo", "up")
            sh("ip", "-n", namespace, "link", "set", link, "up")
            links = sh("ip", "-n", namespace, "-o", "link", "show", "up").stdout
            assert " lo:" in links and link in links, links
        yield first, second
    finally:
        for namespace in (second, first):
            end_namespace(namespace)
        left = sh("ip", "netns", "list", check=False).stdout
        assert first not in left and second not in left, left
