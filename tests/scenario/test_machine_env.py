"""`iropro run`'s two-address mode: the simulator's and the product's processes get their own
ROS_IP (and no ROS_HOSTNAME, which would win) only when IROPRO_RUN_SIM_IP / IROPRO_RUN_STACK_IP
are set."""

from __future__ import annotations

import pytest

from iropro_testbed.scenario.runner import SIM_IP, STACK_IP, machine_env

MASTER = {"ROS_MASTER_URI": "http://127.0.0.1:40000", "ROS_HOSTNAME": "127.0.0.1", "ROS_HOME": "/tmp/x"}


def test_unset_keeps_everything_on_the_master_address(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(SIM_IP, raising=False)
    monkeypatch.delenv(STACK_IP, raising=False)
    assert machine_env(MASTER, "sim") == MASTER and machine_env(MASTER, "stack") == MASTER
    assert machine_env(MASTER, "sim") is not MASTER  # a copy: the master's own env stays as it is


def test_each_role_gets_its_address(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(SIM_IP, "127.0.0.2")
    monkeypatch.setenv(STACK_IP, " 127.0.0.3 ")
    sim, stack = machine_env(MASTER, "sim"), machine_env(MASTER, "stack")
    assert sim == {"ROS_MASTER_URI": "http://127.0.0.1:40000", "ROS_HOME": "/tmp/x", "ROS_IP": "127.0.0.2"}
    assert stack["ROS_IP"] == "127.0.0.3" and "ROS_HOSTNAME" not in stack
    assert MASTER["ROS_HOSTNAME"] == "127.0.0.1"
    monkeypatch.setenv(STACK_IP, "")
    assert machine_env(MASTER, "stack") == MASTER and machine_env(MASTER, "sim")["ROS_IP"] == "127.0.0.2"
