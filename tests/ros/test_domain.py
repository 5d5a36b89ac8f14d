"""Domain leases: no two graphs on one host share an id; the caller's id is honoured."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tractor_ride_ros.ros.domain import (
    DOMAIN_IDS,
    VALID_DOMAIN_IDS,
    DomainError,
    lease_domain,
    parse_domain_id,
)


def test_leases_held_at_once_never_share_an_id() -> None:
    leases = [lease_domain({}) for _ in range(5)]
    try:
        ids = [lease.domain_id for lease in leases]
        assert len(set(ids)) == len(ids)
        assert all(domain_id in DOMAIN_IDS for domain_id in ids)
    finally:
        for lease in leases:
            lease.release()


def test_an_id_leased_by_another_process_is_not_handed_out() -> None:
    with lease_domain({}) as mine:
        code = (
            "from tractor_ride_ros.ros.domain import lease_domain\n"
            f"lease = lease_domain({{'ROS_DOMAIN_ID': '{mine.domain_id}'}}, timeout=0.2)\n"
        )
        result = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=False
        )
    assert result.returncode != 0
    assert "no ROS domain id free" in result.stderr


def test_the_callers_domain_is_the_only_one_leased_and_waits_its_turn() -> None:
    environ = {"ROS_DOMAIN_ID": "77"}
    with lease_domain(environ) as first:
        assert first.domain_id == 77
        with pytest.raises(DomainError, match="no ROS domain id free"):
            lease_domain(environ, timeout=0.1)
    with lease_domain(environ) as again:
        assert again.domain_id == 77


@pytest.mark.parametrize("text", ["abc", "-1", "233", "1.5", "\u00b2", "\u0663"])
def test_a_malformed_ros_domain_id_is_refused_with_its_value(text: str) -> None:
    with pytest.raises(DomainError, match=f"ROS_DOMAIN_ID must be .* got {text!r}"):
        lease_domain({"ROS_DOMAIN_ID": text})


@pytest.mark.parametrize("domain_id", [0, 101, 102, 214, 215, 232])
def test_a_caller_may_choose_any_id_ros_2_documents(domain_id: int) -> None:
    assert parse_domain_id(str(domain_id)) == domain_id


def test_the_ids_chosen_without_the_caller_keep_to_the_safe_range_without_0() -> None:
    assert set(DOMAIN_IDS) <= set(VALID_DOMAIN_IDS)
    assert 0 not in DOMAIN_IDS  # everyone's default
    assert max(DOMAIN_IDS) == 101  # 102-214 meet Linux's default ephemeral ports


@pytest.mark.parametrize("domain_id", [150, 232])
def test_a_callers_id_beyond_the_safe_range_is_leased_as_asked(domain_id: int) -> None:
    with lease_domain({"ROS_DOMAIN_ID": f" {domain_id} "}) as lease:
        assert lease.domain_id == domain_id
