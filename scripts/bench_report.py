"""Opens a report page 5 times in fresh headless Chromium pages and prints
its size and the median time from navigation to the page drawn
(`body[data-ready=true]`: tables decoded, every picture and table built).
Run by scripts/bench-report.sh."""

import os
import statistics
import sys
import time
from pathlib import Path

from playwright.sync_api import sync_playwright

page_file = Path(sys.argv[1]).resolve()
times = []
with sync_playwright() as p:
    b = p.chromium.launch(executable_path=os.environ.get("CHROMIUM", "/usr/bin/chromium"),
                          args=["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                                "--disable-component-update", "--disable-sync", "--no-first-run"])
    for _ in range(5):
        ctx = b.new_context(viewport={"width": 1400, "height": 900})
        page = ctx.new_page()
        t0 = time.perf_counter()
        page.goto(page_file.as_uri())
        page.wait_for_selector("body[data-ready=true]", timeout=60_000)
        times.append(time.perf_counter() - t0)
        ctx.close()
    b.close()
print(f"{page_file}: {page_file.stat().st_size / 1e6:.2f} MB; open to drawn: median {statistics.median(times):.2f} s "
      f"(min {min(times):.2f}, max {max(times):.2f}) over {len(times)} opens")
