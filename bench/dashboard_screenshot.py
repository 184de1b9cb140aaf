"""docs/dashboard.png: the dashboard of the paper's log replayed (`make
dashboard-png`; needs chromium, chromium-driver and selenium, as `make test`
installs them). Usage: python bench/dashboard_screenshot.py [OUT.png]"""
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from dashboard_run import CASE, LOG, ROOT, Dashboard, browser, wait_for  # noqa: E402


def main() -> int:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "dashboard.png"
    dash = Dashboard(str(CASE), "--replay", str(LOG), "--speed", "6", "--lost-after", "5", "--formation-bin", "0.05m")
    drv = browser(1400, 1250)
    try:
        drv.get(dash.url)
        # most of the log (the bit on bottom, tuning), still live
        wait_for(drv, lambda s: s["plotted"] >= 780, 60)
        time.sleep(0.6)
        drv.save_screenshot(str(out))
    finally:
        drv.quit()
        dash.stop()
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
