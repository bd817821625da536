"""Bad inputs on every path get a clear error; valid extremes a correct result.

The cases are those of the campaign (tests/support/bad_input_campaign.py, which prints
the count table): dataclass fields, params= overrides, metric fields, road and
comfort arrays, optimisation options and bounds, files, every CLI subcommand
(exit status 2, one line naming the flag), interrupted sweep journals and
numerical extremes checked against physical limits.
"""

from __future__ import annotations

import bad_input_campaign as campaign
import pytest

CASES = [c for c in campaign.all_cases() if c.fast]


@pytest.mark.parametrize("case", CASES, ids=[f"{c.category}: {c.name}" for c in CASES])
def test_case_fails_clearly_or_is_correct(case):
    outcome = campaign.classify(case)
    assert outcome.kind in ("clear", "correct"), outcome.detail


def test_the_campaign_covers_every_category_with_at_least_300_cases():
    cases = campaign.all_cases()
    assert len(cases) >= 300
    assert {c.category for c in cases} == set(campaign.CATEGORIES)
    cli = {c.name.split()[1] for c in cases if c.category == "CLI"}
    assert cli >= {"reproduce", "frf", "converge", "modes", "optimize", "sensitivity", "sweep",
                   "pareto", "explore", "fit-material"}


def test_a_sweep_killed_mid_run_resumes_with_no_point_lost_or_recomputed(tmp_path):
    """SIGKILL a sweep subprocess after about a third of its points, resume in process:
    the journaled points are not recomputed, the others are, and the table is
    identical to a fresh run's."""
    r = campaign.killed_sweep(tmp_path)
    assert r["ok"], r
    assert r["recomputed"] == 24 - r["resumed"] and r["resumed"] >= 8
