"""report.html of every kind of result folder, opened from its file in
headless Chromium: it loads with no console error and no network request,
every picture and table is there, hovering and clicking show the rows of
the Parquet tables, the depth axis zooms, the tables filter and sort."""

import json
import os
import re
import time
from pathlib import Path

import polars as pl
import pytest

from conftest import BIG_SAMPLES, drillsweep

# The page carries numbers to single precision, shown to 7 digits.
REL = 2e-6
# docs/report.md states these for a Volve-sized envelope (17,883 samples).
BIG_OPEN_S = 3.0
BIG_MAX_BYTES = 12_000_000


def same(shown: str, value) -> bool:
    if value is None:
        return shown == ""
    if isinstance(value, bool):
        return shown == str(value).lower()
    if isinstance(value, (int, float)):
        return abs(float(shown) - value) <= REL * max(abs(value), 1e-300)
    return shown == str(value)


def assert_row(shown: dict, row: dict):
    checked = 0
    for k, v in shown.items():
        if k in row:
            assert same(v, row[k]), f"{k}: page {v!r}, table {row[k]!r}"
            checked += 1
    assert checked >= 3, f"too few columns compared: {shown}"


def clean(o):
    assert o.errors == [], o.errors
    outside = [u for u in o.requests if not u.startswith("file://")]
    assert outside == [], f"network requests: {outside}"


def screenshot(o, name):
    d = os.environ.get("REPORT_SCREENSHOTS")
    if d:
        Path(d).mkdir(parents=True, exist_ok=True)
        o.page.screenshot(path=str(Path(d) / f"{name}.png"), full_page=False)


def every_table_and_chart(o):
    meta = json.loads(o.page.locator("#data").text_content())["meta"]
    for ch in meta["charts"]:
        assert o.page.locator(f'section[data-view="{ch["kind"]}"] svg.chart').count() >= 1, ch["kind"]
    tables = [p.stem for p in o.folder.glob("*.parquet")]
    assert tables
    for t in tables:
        assert o.page.locator(f'table.data[data-table="{t}"]').count() == 1, t
    return meta


def hover_cells(o, cases: pl.DataFrame, chart="map", n=4):
    cells = o.page.locator(f'svg[data-chart="{chart}"] rect.cell')
    assert cells.count() > 0
    for k in range(0, cells.count(), max(1, cells.count() // n)):
        cell = cells.nth(k)
        cid = int(cell.get_attribute("data-case-id"))
        cell.hover()
        shown = o.tip()
        assert shown["case_id"] == str(cid)
        assert_row(shown, cases.filter(pl.col("case_id") == cid).row(0, named=True))


def click_at(o, chart_sel, frac_x, frac_y):
    chart = o.page.locator(chart_sel).first
    chart.scroll_into_view_if_needed()
    box = chart.bounding_box()
    o.page.mouse.click(box["x"] + frac_x * box["width"], box["y"] + frac_y * box["height"])


def test_the_main_job_writes_its_report_and_it_opens_clean(folders, open_report):
    o = open_report(folders["main"])
    clean(o)
    meta = every_table_and_chart(o)
    assert [c["kind"] for c in meta["charts"]] == ["envelope_well", "depth"]
    text = o.page.locator('section[data-view="manifest"]').inner_text()
    assert "Depth sweep `reservoir-section`" in text and "cases done (0 failed)" in text
    screenshot(o, "main-job")


def test_clicking_a_depth_of_the_diagram_shows_that_case(folders, open_report):
    o = open_report(folders["main"])
    cases = pl.read_parquet(folders["main"] / "cases.parquet")
    svg = o.page.locator('svg[data-chart="depth"]').first
    d = {k: float(svg.get_attribute(f"data-{k}")) for k in ("left", "right", "width")}
    d0, d1 = map(float, svg.get_attribute("data-domain").split(","))
    direction = svg.get_attribute("data-direction")
    for depth in (1500.0, 1650.0, 1800.0):
        frac = (d["left"] + (depth - d0) / (d1 - d0) * (d["right"] - d["left"])) / d["width"]
        click_at(o, 'svg[data-chart="depth"]', frac, 0.5)
        assert o.page.locator("#details").get_attribute("data-table") == "cases"
        shown = o.selected()
        row = (cases.filter(pl.col("direction") == direction)
               .with_columns((pl.col("depth_m") - depth).abs().alias("gap")).sort("gap").row(0, named=True))
        assert shown["case_id"] == str(row["case_id"])
        assert_row(shown, row)


def test_the_depth_axis_zooms(folders, open_report):
    o = open_report(folders["main"])
    card = o.page.locator('section[data-view="envelope_well"]')
    card.locator('input[data-zoom="from"]').fill("1600")
    card.locator('input[data-zoom="to"]').fill("1620")
    card.locator('button[data-zoom="apply"]').click()
    svg = card.locator("svg.chart")
    assert svg.get_attribute("data-domain") == "1600,1620"
    ticks = [float(t) for t in svg.locator("text.ytick").all_text_contents()]
    assert ticks and min(ticks) >= 1600 and max(ticks) <= 1620
    # A click in the zoomed picture is a sample of the zoomed stretch.
    click_at(o, 'svg[data-chart="envelope_well"]', 0.5, 0.5)
    shown = o.selected()
    assert 1600 <= float(shown["depth_m"]) <= 1620
    op = pl.read_parquet(folders["main"] / "operating.parquet")
    assert_row(shown, op.filter((pl.col("depth_m") - float(shown["depth_m"])).abs() < 1e-3).row(0, named=True))
    box = svg.bounding_box()
    o.page.mouse.move(box["x"] + 0.45 * box["width"], box["y"] + 0.3 * box["height"])
    assert 1600 <= float(o.tip()["depth_m"]) <= 1620
    screenshot(o, "main-job-zoomed")
    card.locator('button[data-zoom="reset"]').click()
    assert svg.get_attribute("data-domain") != "1600,1620"


def test_hovering_a_map_cell_shows_that_case(folders, open_report):
    o = open_report(folders["grid"])
    clean(o)
    every_table_and_chart(o)
    cases = pl.read_parquet(folders["grid"] / "cases.parquet")
    hover_cells(o, cases)
    # The third axis (rock stiffness) is a choice; the other value redraws.
    sel = o.page.locator('select[data-facet="k_c_n_per_m"]')
    sel.select_option(index=1)
    hover_cells(o, cases)
    kc = float(o.tip()["k_c_n_per_m"])
    assert abs(kc - cases["k_c_n_per_m"].max()) < 1.0


def test_a_cases_trajectory_from_the_command_the_page_gives(folders, open_report):
    """The page gives the command that reruns a case; run as given, it
    writes the case's picture where the next report shows it."""
    o = open_report(folders["grid"])
    cell = o.page.locator('svg[data-chart="map"] rect.cell').nth(3)
    cid = cell.get_attribute("data-case-id")
    cell.click()
    cmd = o.page.locator("#details pre.cmd").inner_text().split()
    assert cmd[:2] == ["drillsweep", "simulate"]
    plot_dir = cmd[cmd.index("--plot-dir") + 1]
    assert plot_dir == f"grid/cases/{cid}"
    cmd[cmd.index("--plot-dir") + 1] = str(folders["grid"] / "cases" / cid)
    drillsweep(*cmd[1:])
    drillsweep("report", folders["grid"])
    o = open_report(folders["grid"])
    clean(o)
    o.page.locator(f'svg[data-chart="map"] rect.cell[data-case-id="{cid}"]').click()
    img = o.page.locator("#details img")
    img.scroll_into_view_if_needed()
    assert img.get_attribute("src") == f"cases/{cid}/case.svg"
    assert o.page.evaluate("(i) => i.complete && i.naturalWidth > 0", img.element_handle())


def test_a_census_map_shows_each_cases_attractors(folders, open_report):
    o = open_report(folders["census"])
    clean(o)
    every_table_and_chart(o)
    cases = pl.read_parquet(folders["census"] / "cases.parquet")
    hover_cells(o, cases, chart="census_map")
    cell = o.page.locator('svg[data-chart="census_map"] rect.cell').first
    cell.click()
    cid = int(cell.get_attribute("data-case-id"))
    att = pl.read_parquet(folders["census"] / "attractors.parquet").filter(pl.col("case_id") == cid)
    assert f"Attractors of case {cid}" in o.page.locator("#details").inner_text()
    tables = o.page.locator("#details table.attractor")
    assert tables.count() == att.height
    for k in range(att.height):
        rows = tables.nth(k).locator("tr")
        shown = {rows.nth(i).locator("td").nth(0).inner_text(): rows.nth(i).locator("td").nth(1).inner_text()
                 for i in range(rows.count())}
        assert_row(shown, att.filter(pl.col("attractor_id") == int(shown["attractor_id"])).row(0, named=True))
    screenshot(o, "census")


def test_a_continuation_shows_its_branches_points_and_curves(folders, open_report):
    o = open_report(folders["continuation"])
    clean(o)
    meta = every_table_and_chart(o)
    assert {c["kind"] for c in meta["charts"]} == {"branches", "curves"}
    points = pl.read_parquet(folders["continuation"] / "points.parquet")
    marks = o.page.locator('svg[data-chart="branches"] circle[data-point]')
    assert marks.count() == points.filter(pl.col("x_max_m").is_not_null()).height
    mark = marks.first
    mark.scroll_into_view_if_needed()
    box = mark.bounding_box()
    o.page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    shown = o.tip()
    assert shown["kind"] in set(points["kind"])
    o.page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    assert o.page.locator("#details").get_attribute("data-table") in ("points", "branches")


def test_an_envelope_shows_each_interval(folders, open_report):
    o = open_report(folders["envelope"])
    clean(o)
    every_table_and_chart(o)
    env = pl.read_parquet(folders["envelope"] / "envelope.parquet")
    bars = o.page.locator('svg[data-chart="envelope_pairs"] rect.bar')
    assert bars.count() == env.height
    for k in (0, env.height // 2, env.height - 1):
        bars.nth(k).hover()
        shown = o.tip()
        row = env.row(int(bars.nth(k).get_attribute("data-row")), named=True)
        assert_row(shown, row)


def test_tables_filter_and_sort(folders, open_report):
    o = open_report(folders["main"])
    cases = pl.read_parquet(folders["main"] / "cases.parquet")
    view = o.page.locator('section[data-view="cases"]')
    view.locator('input[data-filter="cases"]').fill("direction=backward depth_m>1600")
    want = cases.filter((pl.col("direction") == "backward") & (pl.col("depth_m") > 1600)).height
    assert view.locator("span[data-matching]").get_attribute("data-matching") == str(want)
    view.locator('th[data-col="x_max_max_m"]').click()
    first = view.locator("tbody tr").first.locator("td").nth(cases.columns.index("x_max_max_m")).inner_text()
    least = cases.filter((pl.col("direction") == "backward") & (pl.col("depth_m") > 1600))["x_max_max_m"].min()
    assert same(first, least)
    view.locator("tbody tr").first.click()
    assert o.page.locator("#details").get_attribute("data-table") == "cases"


def test_a_volve_sized_envelope_report_opens_fast_and_small(folders, browser, open_report):
    page = folders["big"] / "report.html"
    size = page.stat().st_size
    assert pl.read_parquet(folders["big"] / "operating.parquet").height == BIG_SAMPLES
    assert size < BIG_MAX_BYTES, f"{size} bytes"
    t0 = time.perf_counter()
    o = open_report(folders["big"])
    opened = time.perf_counter() - t0
    clean(o)
    print(f"\n{BIG_SAMPLES}-sample envelope report: {size / 1e6:.2f} MB, open to drawn in {opened:.2f} s")
    # A time is a benchmark's figure, not a test's verdict (the machine's
    # speed is not the page's): scripts/bench-report.sh sets REPORT_TIMING.
    if os.environ.get("REPORT_TIMING"):
        assert opened < BIG_OPEN_S, f"{opened:.2f} s"
    click_at(o, 'svg[data-chart="envelope_well"]', 0.5, 0.9)
    assert o.page.locator("#details").get_attribute("data-table") == "operating"
    screenshot(o, "volve-sized-envelope")
