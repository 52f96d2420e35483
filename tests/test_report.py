"""The report a newcomer reads (issue 22 item 6) and the refinement's Fig. 12 and progress (item 5):
figures that open full size, captions that say what they show, the kind of every reference
beside its value, the hyperbolas of the pass, and a progress line per vehicle and iteration.

One reduced refinement (Table 2's soln 3 on 30 nodes, no node doubling: about 10 s) is run for
real through the CLI with run.progress=true and reported with `aga-studio report`."""

from __future__ import annotations

import base64
import html
import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from browser import Browser, chromium_path

from aga_studio.builtin.studies.refinement import PLANE_EXTENT_RADII, figures
from aga_studio.report import caption
from aga_studio.store import read_provenance
from aga_studio.trajectory.aga import AgaScenario
from conftest import cli_in_process, run_cli

REDUCED = ["+study=mars_refinement", "study.vehicles=[soln3]", "trajectory.nodes=30",
           "study.node_doubling_check=false"]
FIGURE = re.compile(r'<figure id="(?P<id>[^"]+)">(?P<body>.*?)</figure>', re.S)


@pytest.fixture(scope="module")
def refined(tmp_path_factory):
    work = tmp_path_factory.mktemp("refined")
    result = run_cli("run", *REDUCED, "run.progress=true", "hydra.run.dir=run",
                     f"run.cache_dir={work / 'cache'}", cwd=work)
    assert result.returncode == 0, result.stderr[-3000:]
    # the report command through the CLI's own main in this process (conftest.cli_in_process)
    report = cli_in_process("report", str(work / "run"), cwd=work)
    assert report.returncode == 0, report.stderr
    return work, work / "run", result


def _scenario(run: Path) -> AgaScenario:
    config = read_provenance(run)["config"]
    planet, study = config["planet"], config["study"]
    return AgaScenario(planet["mu_m3_s2"], planet["radius_m"],
                       planet["atmosphere_interface_altitude_m"], study["v_inf_minus_m_s"],
                       study["heliocentric_speed_m_s"], math.radians(study["approach_angle_deg"]))


def test_captions_name_the_paper_figure_and_the_vehicle_not_the_file(tmp_path):
    rename = {"soln1": "max_velocity", "soln3": "min_heating"}
    text = caption(tmp_path / "temperature_leading_edge_min_heating.png", tmp_path, rename)
    assert text.startswith("Fig. 16 of the paper: leading-edge") and "min_heating" in text
    # soln 2's counterpart has no figure in the paper: said, not given soln 1's number
    text = caption(tmp_path / "temperature_centerline_intermediate.png", tmp_path, rename)
    assert "Fig." not in text.partition("(")[0] and "soln1 and soln3 only" in text
    assert caption(tmp_path / "shapes.png", tmp_path, {}).startswith("Fig. 8 of the paper")
    assert "refinement_trajectory" not in caption(tmp_path / "refinement_trajectory.png",
                                                  tmp_path, {})


@pytest.mark.slow
def test_the_refinement_prints_progress_per_vehicle_and_iteration(refined):
    _, run, result = refined
    lines = result.stderr.replace("\r", "\n").splitlines()
    bar = [line for line in lines if line.startswith("refining soln3 (1 of 1)")]
    assert bar, result.stderr[-2000:]
    last = re.search(r": (\d+)iteration .*V_s\+ ([\d.]+) m/s, violation ([\d.e+-]+)", bar[-1])
    assert last, bar[-1]
    row = pd.read_parquet(run / "refinement.parquet").iloc[0]
    # IPOPT reports its start point and then every iteration
    assert int(last.group(1)) == row["iterations"] + 1
    # the bar shows the problem's V_s+ (IPOPT's objective is it / 1e4); the table's is
    # recomputed from the exit state by the patched conics: they agree to the NLP tolerance
    assert float(last.group(2)) == pytest.approx(row["v_s_plus_m_s"], abs=0.5)
    assert float(last.group(3)) < 1e-6


@pytest.mark.slow
def test_no_progress_lines_when_run_progress_is_false(tmp_path):
    result = run_cli("run", *REDUCED, "run.progress=false", "trajectory.max_iterations=3",
                     "hydra.run.dir=run", cwd=tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "refining" not in result.stderr and "iteration" not in result.stderr


def _conic_radius_m(entry: pd.Series, scenario: AgaScenario, angle: np.ndarray) -> np.ndarray:
    """The radius at polar angle `angle` of the two-body conic through a stored state, from its
    Cartesian eccentricity vector e = ((V^2 - mu/r) r - (r.v) v) / mu and h = |r x v|: an
    independent route from physics.flyby.true_anomaly_rad, which the figure uses."""
    mu, r = scenario.mu_m3_s2, scenario.planet_radius_m + entry.altitude_m
    lon, gamma, speed = math.radians(entry.lon_deg), math.radians(entry.gamma_deg), entry.speed_m_s
    position = r * np.array([math.cos(lon), math.sin(lon)])
    radial, along = np.array([math.cos(lon), math.sin(lon)]), np.array([-math.sin(lon),
                                                                         math.cos(lon)])
    velocity = speed * (math.sin(gamma) * radial + math.cos(gamma) * along)
    e = ((speed**2 - mu / r) * position - position @ velocity * velocity) / mu
    h = position[0] * velocity[1] - position[1] * velocity[0]
    return h**2 / mu / (1.0 + e[0] * np.cos(angle) + e[1] * np.sin(angle))


@pytest.mark.slow
def test_fig12_draws_the_hyperbolas_through_the_entry_and_exit_states(refined, tmp_path):
    _, run, _ = refined
    scenario = _scenario(run)
    trajectory = pd.read_parquet(run / "trajectory.parquet")
    arcs = figures(pd.read_parquet(run / "refinement.parquet"), trajectory, scenario, tmp_path)
    assert (tmp_path / "refinement_trajectory.png").is_file()
    rows = trajectory[trajectory.vehicle == "soln3"]
    far = math.hypot(1.0, 1.0) * PLANE_EXTENT_RADII * scenario.planet_radius_m
    for part, state, touching in (("incoming", rows.iloc[0], -1), ("outgoing", rows.iloc[-1], 0)):
        xy = arcs["soln3"][part]
        radius, angle = np.hypot(xy[:, 0], xy[:, 1]), np.arctan2(xy[:, 1], xy[:, 0])
        # it meets the atmospheric arc at the interface state and reaches the panel's corner
        r_state = scenario.planet_radius_m + state.altitude_m
        lon = math.radians(state.lon_deg)
        assert xy[touching] == pytest.approx(r_state * np.array([math.cos(lon), math.sin(lon)]),
                                             abs=1e-3)  # m
        assert radius[-1 - touching] == pytest.approx(far, rel=1e-9)
        # outside the atmosphere: every point above the interface (to a metre)
        assert radius.min() >= scenario.planet_radius_m + scenario.interface_altitude_m - 1.0
        # two points of the arc on the conic of the state (rel. 1e-9: both are exact formulas)
        for index in (50, 150):
            assert radius[index] == pytest.approx(
                _conic_radius_m(state, scenario, angle[index]), rel=1e-9)
    # in on the approach side, out on the far side: the angle swept outside the atmosphere
    # adds to the atmospheric arc the bending of the table (Fig. 13's), to a degree
    incoming, outgoing = arcs["soln3"]["incoming"], arcs["soln3"]["outgoing"]
    bending = pd.read_parquet(run / "refinement.parquet").iloc[0]["bending_deg"]
    direction_in = incoming[1] - incoming[0]
    direction_out = outgoing[-1] - outgoing[-2]
    cross = direction_in[0] * direction_out[1] - direction_in[1] * direction_out[0]
    turn = math.degrees(math.atan2(cross, direction_in @ direction_out))
    print(f"turn {turn:.2f} deg, bending {bending:.2f} deg")
    # the arcs stop at 4.2 planet radii, short of the asymptotes (72.4 against 73.2 deg on
    # 30 nodes): within 2 deg
    assert turn == pytest.approx(bending, abs=2.0)


def _tables(page: str) -> list[list[list[str]]]:
    tables = []
    for table in re.findall(r"<table>(.*?)</table>", page, re.S):
        rows = re.findall(r"<tr>(.*?)</tr>", table, re.S)
        tables.append([[html.unescape(c) for c in re.findall(r"<t[hd][^>]*>(.*?)</t[hd]>", row)]
                       for row in rows])
    return tables


@pytest.mark.slow
def test_report_figures_open_full_size_with_captions_and_every_reference_has_its_kind(refined):
    _, run, _ = refined
    page = (run / "report.html").read_text()
    assert "<script" not in page and "http://" not in page and "https://" not in page
    figures_found = {match["id"]: match["body"] for match in FIGURE.finditer(page)}
    pngs = sorted(run.glob("*.png"))
    assert len(figures_found) == len(pngs) >= 5
    for figure_id, body in figures_found.items():
        # the link targets the figure itself (the CSS view of :target shows it full size) and
        # holds the stored image, byte for byte: the full-size file, not a thumbnail
        link = re.search(r'<a class="open" href="#([^"]+)"[^>]*><img[^>]*alt="([^"]+)" '
                         r'src="data:image/png;base64,([^"]+)"></a>', body)
        assert link and link.group(1) == figure_id, body[:300]
        stem = link.group(2)
        assert base64.b64decode(link.group(3)) == (run / f"{stem}.png").read_bytes()
        text = html.unescape(re.sub(r"<[^>]+>", "", re.search(
            r"<figcaption>(.*?)</figcaption>", body, re.S).group(1)))
        assert not text.startswith(stem) and len(text) > 40, text
    trajectory = next(b for i, b in figures_found.items() if i.endswith("refinement_trajectory"))
    assert "Fig. 12 of the paper" in trajectory and "hyperbola" in trajectory
    assert "Vehicle: soln3" in trajectory
    # the deviation table: the kind of each reference beside its value, as the study declares
    declared = {ref["quantity"]: ref["kind"] for ref in read_provenance(run)["config"]
                ["references"]}
    table = next(t for t in _tables(page) if t[0][:3] == ["quantity", "reference kind",
                                                           "reference"])
    assert "paper value" not in page
    kinds = {row[0]: row[1] for row in table[1:]}
    assert kinds == {q: k for q, k in declared.items() if q in kinds} and len(kinds) == len(
        declared)
    # this study has limit and consistency targets, none of them called the paper's
    assert {"limit", "consistency"} <= set(kinds.values())
    assert all(declared[q] != "paper" for q, k in kinds.items() if k in ("limit", "consistency"))


@pytest.mark.slow
@pytest.mark.skipif(chromium_path() is None, reason="no chromium on this machine: apt-get "
                    "install chromium (.ci/run installs it, so CI always runs this test)")
def test_a_figure_opens_full_size_in_a_real_headless_chromium(refined):
    _, run, _ = refined
    page = (run / "report.html").as_uri()
    figure_id = next(m["id"] for m in FIGURE.finditer((run / "report.html").read_text())
                     if m["id"].endswith("refinement_trajectory"))
    size = (f"(() => {{ const f = document.getElementById('{figure_id}'); const i = "
            "f.querySelector('img'); return [i.getBoundingClientRect().width, i.naturalWidth, "
            "getComputedStyle(f).position, document.documentElement.clientWidth]; })()")
    with Browser(chromium_path()) as browser:
        browser.open(page)
        small, natural, position, _ = browser.evaluate(size)
        browser.evaluate(f"document.querySelector('#{figure_id} a.open').click()")
        large, _, opened, window = browser.evaluate(size)
        browser.evaluate(f"document.querySelector('#{figure_id} a.close').click()")
        _, _, closed, _ = browser.evaluate(size)
        assert browser.console_errors() == []
    assert position == "static" and small <= 32 * 16 + 1  # the 32em thumbnail (16 px em)
    assert opened == "fixed" and closed == "static"
    # opened: the stored image at its size, or the window's width when it is wider (padding 1em)
    assert large == pytest.approx(min(natural, window - 32), abs=2) and large > 1.5 * small
