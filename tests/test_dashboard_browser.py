"""The dashboard in a real browser: `drillcpp dashboard` as a subprocess on a
free loopback port, headless Chromium (Debian's chromium, chromium-driver;
`make test` installs them) driven by selenium. The page loads, its curves
gain points as frames arrive, and its health badge turns lost when the feed
is cut: a replay that ends, and a followed file the test stops appending to.
Skipped only where chromium or chromedriver is not installed."""
import time

import pytest

from dashboard_run import CASE, LOG, Dashboard, browser, chromium_paths, page_state, wait_for

if None in chromium_paths():
    pytest.skip("chromium or chromedriver is not installed (apt-get install chromium chromium-driver; "
                "`make test` does)", allow_module_level=True)


@pytest.fixture(scope="module")
def drv():
    d = browser()
    d.set_page_load_timeout(30)
    yield d
    d.quit()


def test_replay_page_loads_grows_and_goes_lost_when_the_replay_ends(drv):
    # 90 s of log at 5x: 18 s of feed (room for a slow page load on a busy machine), then lost.
    dash = Dashboard(str(CASE), "--replay", str(LOG), "--speed", "5", "--lost-after", "2")
    try:
        assert dash.url.startswith("http://127.0.0.1:")
        drv.get(dash.url)
        assert drv.title == "drillcpp dashboard"
        assert drv.execute_script("return typeof Plotly") == "object", "plotly.js did not load"
        first = wait_for(drv, lambda s: s["plotted"] > 0, 15)
        assert first["badge"] in ("ok", "degraded"), first
        time.sleep(1.5)
        later = wait_for(drv, lambda s: s["plotted"] > first["plotted"], 10)
        assert later["counter"] >= later["plotted"] > first["plotted"]
        rate = (later["frames"] - first["frames"]) / (later["at"] - first["at"])
        assert rate >= 2.0, f"{rate:.1f} frames a second: the page must update at least twice a second"
        assert later["badge"] != "lost", later
        wait_for(drv, lambda s: s["badge"] == "lost", 30)   # no row for --lost-after, then the replay's end
        end = wait_for(drv, lambda s: s["feed"].startswith("ended"), 15)
        assert end["badge"] == "lost" and "the replay ended" in end["feed"], end
        assert end["plotted"] == 900, end  # every row of the log, none lost on the way
        rc, err = dash.interrupt()
        assert rc == 130 and err.strip().endswith("drillcpp: interrupted") and "Traceback" not in err, err
    finally:
        dash.stop()


def test_follow_goes_lost_when_the_file_stops_growing(drv, tmp_path):
    lines = LOG.read_text().splitlines(keepends=True)
    feed = tmp_path / "live.csv"
    feed.write_text("".join(lines[:40]))
    dash = Dashboard(str(CASE), "--follow", str(feed), "--lost-after", "1.5")
    try:
        drv.get(dash.url)
        with feed.open("a") as f:
            for i in range(40, 200, 10):  # 10 rows every 0.1 s
                f.write("".join(lines[i:i + 10]))
                f.flush()
                time.sleep(0.1)
        live = wait_for(drv, lambda s: s["plotted"] >= 199, 15)
        assert live["badge"] != "lost", live
        lost = wait_for(drv, lambda s: s["badge"] == "lost", 10)
        assert lost["feed"].startswith("lost"), lost   # cut, not ended: the follow goes on
        with feed.open("a") as f:             # the feed comes back: so does the badge
            f.write("".join(lines[200:210]))
        back = wait_for(drv, lambda s: s["badge"] != "lost", 10)
        assert back["plotted"] == 209, back
    finally:
        dash.stop()
