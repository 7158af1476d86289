"""The study report (docs/DESIGN.md section 19), `mrcs report`, opened in headless Chromium: no console
error, every run listed and shown, keys flip the image, the value under the cursor is the EXR's, and
the pixels on screen are the tone-mapped EXR's. Without chromium and chromedriver the browser tests
are skipped, except in CI (CI=true), which installs them (scripts/setup.sh)."""
import json
import math
import os
import shutil
import time

import numpy as np
import pytest

import mrcs
from mrcs import analysis
from mrcs.analysis.study_report import Run, imaged_runs
from conftest import CORNELL, ROOT, run_cli

STUDY = {
    "output": "out",
    "defaults": {"scene": CORNELL, "width": 64, "height": 48, "area-samples": 16, "hemicube": 8, "levels": 1},
    "runs": [
        {"id": "full", "method": "full"},
        {"id": "random-c{columns}", "method": "random", "reference": "full", "sweep": {"columns": [20, 80]}},
        {"id": "mrcs-c40", "method": "mrcs", "reference": "full", "rows": 60, "columns": 40},
        {"id": "sparse", "method": "path", "pixels": 400, "spp": 16, "max-bounces": 1},
        {"id": "full-vs-sparse", "method": "full", "reference": "sparse"},
    ],
}
IMAGED = ["random-c20", "random-c80", "mrcs-c40"]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    path = folder / "study.json"
    path.write_text(json.dumps(STUDY))
    mrcs.batch(path, progress=False)
    return path


@pytest.fixture(scope="module")
def page(study):
    """The report as `mrcs report` writes it, half floats."""
    out = study.parent / "report"
    result = run_cli("report", study, "-o", out)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == str(out / "index.html")
    return out / "index.html"


@pytest.fixture(scope="module")
def float_page(study):
    return analysis.report(study, study.parent / "report-float", precision="float", hdr_flip=False)


def chromium_paths():
    return shutil.which("chromium"), shutil.which("chromedriver")


@pytest.fixture(scope="module")
def browser():
    chromium, driver_path = chromium_paths()
    if not (chromium and driver_path):
        if os.environ.get("CI") == "true":
            pytest.fail("CI has no chromium and chromedriver (scripts/setup.sh installs them)")
        pytest.skip("no chromium and chromedriver (apt-get install chromium chromium-driver, as scripts/setup.sh does)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    # --no-sandbox: CI runs as root; --disable-dev-shm-usage: a container's /dev/shm is small.
    for flag in ("--headless=new", "--no-sandbox", "--window-size=1400,1600", "--force-device-scale-factor=1",
                 "--disable-gpu", "--disable-dev-shm-usage"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    yield driver
    driver.quit()


def open_page(driver, path):
    driver.get("file://" + os.fspath(path))
    for _ in range(200):
        if driver.execute_script("return document.body.dataset.ready") == "true":
            break
        time.sleep(0.05)
    else:
        pytest.fail("the page never got ready: %s" % driver.get_log("browser"))
    return driver


def severe(driver):
    return [entry for entry in driver.get_log("browser") if entry["level"] == "SEVERE"]


def press(driver, key):
    from selenium.webdriver.common.action_chains import ActionChains

    ActionChains(driver).send_keys(key).perform()
    settle(driver)


def settle(driver):
    """Waits for every scene's redraw (it decodes asynchronously) to finish."""
    for _ in range(200):
        if not driver.execute_script("return document.querySelectorAll('.scene').length && "
                                     "[...document.querySelectorAll('.scene').keys()].some(i => mrcsReport.state(i).busy)"):
            return
        time.sleep(0.025)
    pytest.fail("the page is still drawing")


def pane_rect(driver, scene, pane):
    return driver.execute_script(
        "const r = document.querySelectorAll('#scene-%d .pane canvas')[%d].getBoundingClientRect();"
        "return [r.left, r.top, r.width, r.height];" % (scene, pane))


def hover_pixel(driver, scene, pane, x, y):
    """Moves the mouse over pixel (x, y) of a pane and returns the readout's values."""
    from selenium.webdriver.common.action_chains import ActionChains

    view = driver.execute_script("return mrcsReport.state(%d).view" % scene)
    canvas = driver.find_elements("css selector", "#scene-%d .pane canvas" % scene)[pane]
    left, top, width, height = pane_rect(driver, scene, pane)
    px = view["x"] + (x + 0.5) * view["zoom"]
    py = view["y"] + (y + 0.5) * view["zoom"]
    ActionChains(driver).move_to_element_with_offset(canvas, int(px - width / 2), int(py - height / 2)).perform()
    readout = driver.find_element("css selector", "#scene-%d .readout" % scene)
    for _ in range(200):  # the readout decodes asynchronously too
        values = json.loads(readout.get_attribute("data-values") or "{}")
        if (values.get("x"), values.get("y")) == (x, y):
            return values
        time.sleep(0.025)
    pytest.fail("no readout at (%d, %d): %s" % (x, y, values))


def test_the_page_loads_without_a_console_error_and_lists_every_run(browser, page, study):
    open_page(browser, page)
    assert severe(browser) == []
    rows = browser.find_elements("css selector", "#scene-0 tbody tr")
    assert [r.get_attribute("data-run") for r in rows] == ["full"] + IMAGED
    assert [r.get_attribute("data-run") for r in browser.find_elements("css selector", "#scene-1 tbody tr")] == \
        ["sparse", "full-vs-sparse"]
    buttons = [b.text for b in browser.find_elements("css selector", "#scene-0 .runs-bar button")]
    assert buttons == ["%d: %s" % (k + 1, r) for k, r in enumerate(IMAGED)]
    # Each run's error in the table is its report's, and its JSON is linked and copied.
    results = {r["id"]: r for r in json.loads((study.parent / "out" / "results.json").read_text())}
    for row in rows[1:]:
        run = row.get_attribute("data-run")
        cells = row.find_elements("tag name", "td")
        assert cells[3].text == "%.2f%%" % (100 * results[run]["relative_rmse"])
        link = cells[-1].find_element("tag name", "a").get_attribute("href")
        assert json.loads(open(link[len("file://"):]).read())["error"]["relative_rmse"] == results[run]["relative_rmse"]
    sparse_row = browser.find_elements("css selector", "#scene-1 tbody tr")[1].find_elements("tag name", "td")
    assert "± %.2f%%" % (100 * results["full-vs-sparse"]["relative_rmse_se"]) in sparse_row[3].text


def test_every_run_is_shown_and_a_number_key_flips_it(browser, page):
    open_page(browser, page)
    state = lambda: browser.execute_script("return mrcsReport.state(0)")
    assert state()["run"] == IMAGED[0]
    shown = {}
    for k, run in enumerate(IMAGED):
        press(browser, str(k + 1))
        assert state()["run"] == run and state()["caption"] == run
        shown[run] = browser.get_screenshot_as_png()
    assert len(set(shown.values())) == len(IMAGED)  # each key showed another image
    press(browser, "r")
    assert state()["showReference"] and state()["caption"] == "reference: full (r)"
    press(browser, "e")
    assert state()["mode"] == "error" and state()["caption"] == IMAGED[-1] + " — relative error"
    press(browser, "f")
    assert state()["mode"] == "flip"
    press(browser, "1")
    assert state()["run"] == IMAGED[0] and state()["mode"] == "flip"
    # Shift and a number put that run in the left pane, to compare with; c the reference again.
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    ActionChains(browser).key_down(Keys.SHIFT).send_keys("3").key_up(Keys.SHIFT).perform()
    settle(browser)
    assert state()["left"] == IMAGED[2] and state()["run"] == IMAGED[0]
    press(browser, "r")
    assert state()["caption"] == IMAGED[2] + " (r)"
    press(browser, "c")
    assert state()["left"] == "full"
    assert severe(browser) == []


@pytest.mark.parametrize("precision", ["half", "float"])
def test_the_value_under_the_cursor_is_the_exrs(browser, page, float_page, study, precision):
    open_page(browser, page if precision == "half" else float_page)
    folder = study.parent / "out"
    ref, run = (analysis.read_exr(folder / (name + ".exr")) for name in ("full", IMAGED[0]))
    rounded = (lambda a: a.astype(np.float16).astype(np.float64)) if precision == "half" else (lambda a: a.astype(np.float64))
    rel = mrcs.relative_error_map(run["RGB"], ref["RGB"], ref["emission"], test_emission=run["emission"])
    for pane in (0, 1):
        for x, y in ((31, 30), (5, 40), (60, 2)):
            values = hover_pixel(browser, 0, pane, x, y)
            assert (values["x"], values["y"]) == (x, y)
            assert values["base"] == rounded(ref["RGB"][y, x]).tolist()
            assert values["run"] == rounded(run["RGB"][y, x]).tolist()
            expected = rounded(np.array(rel[y, x])).item()
            assert (values["relative_error"] is None and math.isnan(expected)) or values["relative_error"] == expected
    assert severe(browser) == []


def tone_mapped_on_screen(driver, scene, pane, width, height):
    """The pane's image as the screenshot shows it: the centre of each image pixel's block."""
    import matplotlib.pyplot as plt
    import io

    shot = plt.imread(io.BytesIO(driver.get_screenshot_as_png()))[..., :3]
    view = driver.execute_script("return mrcsReport.state(%d).view" % scene)
    left, top, _, _ = pane_rect(driver, scene, pane)
    xs = np.floor(left + view["x"] + (np.arange(width) + 0.5) * view["zoom"]).astype(int)
    ys = np.floor(top + view["y"] + (np.arange(height) + 0.5) * view["zoom"]).astype(int)
    screen = np.round(shot[np.ix_(ys, xs)] * 255).astype(int)
    # The pane's caption covers its top left corner: those pixels are the caption's, not the image's.
    c = driver.execute_script("const r = document.querySelectorAll('#scene-%d .pane .caption')[%d]"
                              ".getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom];" % (scene, pane))
    covered = (ys[:, None] >= c[1] - 1) & (ys[:, None] <= c[3] + 1) & (xs[None, :] >= c[0] - 1) & (xs[None, :] <= c[2] + 1)
    screen[covered] = -1
    return screen


def compared(screen, expected):
    """The largest difference between screen and expected where no caption covers the screen."""
    visible = screen[..., 0] >= 0
    return np.abs(screen[visible] - expected[visible]).max()


def test_a_screenshot_shows_the_tone_mapped_exr(browser, page, study):
    import matplotlib.pyplot as plt

    open_page(browser, page)
    folder = study.parent / "out"
    for pane, name in ((0, "full"), (1, IMAGED[0])):
        png = np.round(plt.imread(folder / (name + ".png"))[..., :3] * 255).astype(int)  # mrcs's own tone map
        screen = tone_mapped_on_screen(browser, 0, pane, 64, 48)
        assert screen[screen >= 0].std() > 20  # not blank
        assert compared(screen, png) <= 1  # half floats round a little
    # Exposure is the page's: +1 EV is the EXR at twice the radiance.
    press(browser, "+")
    press(browser, "+")
    exr = analysis.read_exr(folder / (IMAGED[0] + ".exr"))["RGB"].astype(np.float16).astype(np.float32) * 2
    v = np.clip(exr, 0, 1)
    srgb = np.round(255 * np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)).astype(int)
    assert compared(tone_mapped_on_screen(browser, 0, 1, 64, 48), srgb) <= 1


def test_a_sparse_reference_shows_its_sampled_pixels(browser, page, study):
    open_page(browser, page)
    sparse = analysis.read_exr(study.parent / "out" / "sparse.exr")
    sampled = sparse["sampled"].max(axis=-1) > 0
    ys, xs = np.nonzero(sampled)
    values = hover_pixel(browser, 1, 0, xs[3], ys[3])
    assert values["sampled"] is True
    assert values["base"] == sparse["RGB"][ys[3], xs[3]].astype(np.float16).astype(np.float64).tolist()
    ys, xs = np.nonzero(~sampled)
    assert hover_pixel(browser, 1, 0, xs[0], ys[0])["sampled"] is False
    screen = tone_mapped_on_screen(browser, 1, 0, 64, 48)
    visible = screen[..., 0] >= 0
    assert (screen[~sampled & visible] == [38, 40, 48]).all()  # the page's colour of a pixel not traced
    # No HDR-FLIP against a sparse reference; the relative error only on its sampled pixels.
    assert browser.execute_script("return document.querySelector('#scene-1 .toolbar button:nth-of-type(3)').disabled")
    full = analysis.read_exr(study.parent / "out" / "full-vs-sparse.exr")["RGB"]
    rel = mrcs.relative_error_map(full, sparse["RGB"], sparse["emission"], sampled=sparse["sampled"])
    assert np.isnan(rel[~sampled]).all() and np.isfinite(rel[sampled]).sum() > 300
    assert severe(browser) == []


def test_the_table_sorts_by_a_column(browser, page, study):
    open_page(browser, page)
    header = browser.find_elements("css selector", "#scene-0 th")[3]
    header.click()
    results = {r["id"]: r["relative_rmse"] for r in json.loads((study.parent / "out" / "results.json").read_text())
               if r["reference"] == "full"}
    ids = [r.get_attribute("data-run") for r in browser.find_elements("css selector", "#scene-0 tbody tr")]
    assert ids == sorted(results, key=results.get) + ["full"]  # the reference has no error: last
    header.click()
    ids = [r.get_attribute("data-run") for r in browser.find_elements("css selector", "#scene-0 tbody tr")]
    assert ids == sorted(results, key=results.get, reverse=True) + ["full"]


# ---------------------------------------------------------------------------------------------
# Without a browser


def test_the_page_holds_no_network_address_and_its_data_are_local(page):
    text = page.read_text()
    assert "http://" not in text and "https://" not in text
    for name in os.listdir(page.parent / "data"):
        assert name.endswith(".js")


def test_the_runs_with_images_are_each_methods_best_first():
    def run(id, method, error):
        return Run(id, id + ".exr", None, {"method": method, "error": {"relative_rmse": error}})

    runs = [run("r1", "random", 0.3), run("r2", "random", 0.1), run("r3", "random", 0.2), run("m1", "mrcs", 0.5),
            run("m2", "mrcs", 0.4), run("p", "path", None)]
    assert [r.id for r in imaged_runs(runs, 3)] == ["r2", "m2", "p"]  # in the study's order
    assert [r.id for r in imaged_runs(runs, 4)] == ["r2", "r3", "m2", "p"]
    assert [r.id for r in imaged_runs(runs, 100)] == [r.id for r in runs]


def test_a_report_of_renders_reports_takes_the_reference_they_name(tmp_path):
    flags = ["--width", "32", "--height", "24", "--area-samples", "8", "--hemicube", "4", "--levels", "1"]
    assert run_cli("render", CORNELL, *flags, "-o", tmp_path / "full.exr").returncode == 0
    assert run_cli("render", CORNELL, *flags, "--method", "random", "--columns", "10", "-o", tmp_path / "rnd.exr",
                   "--reference", tmp_path / "full.exr").returncode == 0
    index = analysis.report([tmp_path / "rnd.json"], tmp_path / "page")
    spec = json.loads(open(index).read().split('id="report-data">')[1].split("</script>")[0])
    assert spec["scenes"][0]["base"]["id"] == "full" and [r["id"] for r in spec["scenes"][0]["runs"]] == ["rnd"]
    assert sorted(os.listdir(tmp_path / "page" / "reports")) == ["full.json", "rnd.json"]


def test_the_command_line_says_what_is_wrong_in_one_line(tmp_path):
    result = run_cli("report", tmp_path / "none.json", "-o", tmp_path / "page")
    assert result.returncode == 2 and result.stderr.count("\n") == 1
    assert "mrcs: error:" in result.stderr and "none.json" in result.stderr
    import subprocess

    env = dict(os.environ, MRCS_PYTHON=str(tmp_path / "no-python"))
    result = subprocess.run([os.path.join(ROOT, "build", "mrcs"), "report", "x.json", "-o", str(tmp_path)],
                            capture_output=True, text=True, env=env)
    assert result.returncode == 2 and "MRCS_PYTHON=" in result.stderr and "not an executable" in result.stderr
    assert "--max-runs" in run_cli("report", "--help").stdout
