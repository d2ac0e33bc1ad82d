"""Fixtures of the browser tests: result folders of every kind, made by the
release binary, and a headless Chromium driven by Playwright."""

import os
import shutil
import subprocess
from pathlib import Path

import polars as pl
import pytest
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("DRILLSWEEP_BIN", str(ROOT / "target/release/drillsweep"))
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
# A logged well of Volve F-5's size (docs/report.md).
BIG_SAMPLES = 17_883


def drillsweep(*args):
    r = subprocess.run([BIN, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, f"drillsweep {' '.join(map(str, args))}: {r.stderr[-2000:]}"
    return r


def tiled_envelope(main: Path, out: Path, samples: int):
    """An envelope along a well of `samples` samples: the main job's
    envelope repeated down the hole, each copy shifted by the section's
    length, so the page has the rows and shapes of a real log of that size."""
    out.mkdir()
    op = pl.read_parquet(main / "operating.parquet")
    env = pl.read_parquet(main / "envelope.parquet")
    span = op["to_m"].max() - op["from_m"].min() + 1.0
    ops, envs, k = [], [], 0
    while sum(o.height for o in ops) < samples:
        s = k * span
        ops.append(op.with_columns(pl.col("from_m") + s, pl.col("to_m") + s, pl.col("depth_m") + s))
        envs.append(env.with_columns(pl.col("depth_m") + s))
        k += 1
    big = pl.concat(ops).head(samples)
    deepest = big["depth_m"].max()
    pl.concat(envs).filter(pl.col("depth_m") <= deepest).write_parquet(out / "envelope.parquet")
    big.write_parquet(out / "operating.parquet")
    shutil.copy(main / "envelope.json", out / "manifest.json")
    drillsweep("report", out)


@pytest.fixture(scope="session")
def folders(tmp_path_factory):
    t = tmp_path_factory.mktemp("reports")
    main = os.environ.get("REPORT_MAIN_JOB")
    if main:
        # The main job's folder from CI's run: its report is what it wrote.
        main = Path(main)
    else:
        main = t / "main"
        drillsweep("run", "sweeps/reservoir-section.toml", "--out", main, "--quiet")
    drillsweep("grid", "--rpm", "60:200:8", "--wob-klbf", "2:10:5", "--kc-n-per-m", "6e6",
               "--depth-m", "1800", "--census", "4", "--out", t / "census", "--quiet")
    drillsweep("grid", "--rpm", "60:200:8", "--wob-klbf", "2:10:3", "--kc-n-per-m", "6e6:1.2e7:2",
               "--depth-m", "1800", "--out", t / "grid", "--quiet")
    drillsweep("continue", "--depth-m", "1800", "--kc-n-per-m", "1.09e7", "--set", "s0_m=0",
               "--param", "rpm", "--from", "20", "--to", "200", "--second", "wob_klbf=6:10:2",
               "--out", t / "continuation")
    drillsweep("envelope", "--depth-m", "1700:1800:2", "--wob-klbf", "4:12:3", "--kc-n-per-m", "1.09e7",
               "--rpm", "20:200", "--check-starts", "2", "--stick-slip-edge", "flat-cycles",
               "--out", t / "envelope")
    tiled_envelope(main, t / "big", BIG_SAMPLES)
    return {"main": main, "census": t / "census", "grid": t / "grid",
            "continuation": t / "continuation", "envelope": t / "envelope", "big": t / "big"}


@pytest.fixture(scope="session")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"],
        )
        yield b
        b.close()


class Opened:
    """A report open in a page, with what the page logged and asked for."""

    def __init__(self, browser, folder: Path):
        self.folder = folder
        self.errors, self.requests = [], []
        self.context = browser.new_context(viewport={"width": 1400, "height": 900})
        self.page = self.context.new_page()
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto((folder / "report.html").as_uri())
        self.page.wait_for_selector("body[data-ready=true]", timeout=30_000)

    def tip(self):
        """The tooltip's rows as a dict."""
        rows = self.page.locator("#tip table.kv tr")
        return {rows.nth(i).locator("td").nth(0).inner_text(): rows.nth(i).locator("td").nth(1).inner_text()
                for i in range(rows.count())}

    def selected(self):
        rows = self.page.locator("#details > table.kv").first.locator("tr")
        return {rows.nth(i).locator("td").nth(0).inner_text(): rows.nth(i).locator("td").nth(1).inner_text()
                for i in range(rows.count())}

    def close(self):
        self.context.close()


@pytest.fixture
def open_report(browser):
    opened = []

    def go(folder):
        o = Opened(browser, Path(folder))
        opened.append(o)
        return o

    yield go
    for o in opened:
        o.close()
