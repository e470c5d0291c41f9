// Browser test of the viewer (issue 5): drives Debian's Chromium headless with
// playwright-core. Usage: node tests/browser.mjs URL OUT_DIR EXPECTED_AGENTS [QUERY]
// (QUERY, e.g. "?frame=3&overlay=hazard": the page is opened again with that
// view state, issue 34, and what it shows is reported)
// Checks that the canvas is drawn (not blank), that the agent count shown is the
// run's, and that scrubbing changes the frame (and the picture); saves screenshots.
import { join } from "node:path";
import { launch } from "./chromium.mjs";

const [url, out, expected, query] = process.argv.slice(2);
const { ctx, close } = await launch();
const result = { ok: false };
try {
  const page = ctx.pages()[0] ?? (await ctx.newPage());
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForSelector("body[data-ready='1'][data-rendered='0']", { timeout: 60000 });
  await page.waitForTimeout(500);
  // how many distinct colours the canvas shows (a blank canvas has one)
  const colours = () => page.evaluate(() => {
    const gl = document.querySelector("canvas");
    const c = document.createElement("canvas");
    c.width = 200; c.height = 140;
    const g = c.getContext("2d");
    g.drawImage(gl, 0, 0, 200, 140);
    const d = g.getImageData(0, 0, 200, 140).data;
    const set = new Set();
    let hash = 0;
    for (let i = 0; i < d.length; i += 4) { set.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]); hash = (hash * 31 + d[i] + d[i + 1] * 7 + d[i + 2] * 13) | 0; }
    return { n: set.size, hash };
  });
  const first = await colours();
  await page.screenshot({ path: join(out, "viewer_frame0.png") });
  result.agents_shown = await page.textContent("#count-agents");
  result.label0 = await page.textContent("#frame-label");
  const last = await page.evaluate(() => { const s = document.querySelector("#scrub"); s.value = s.max; s.dispatchEvent(new Event("input")); return Number(s.max); });
  await page.waitForSelector(`body[data-rendered='${last}']`, { timeout: 30000 });
  await page.waitForTimeout(500);
  const second = await colours();
  await page.screenshot({ path: join(out, "viewer_last.png") });
  result.label1 = await page.textContent("#frame-label");
  result.colours = [first.n, second.n];
  result.changed = first.hash !== second.hash;
  result.indoor = await page.evaluate(() => document.body.dataset.indoor ?? "");
  result.surface = await page.evaluate(() => document.body.dataset.surface ?? "");
  if (query) {
    // the view a link gives: the same frame, overlay and camera when reopened
    await page.goto(url + query);
    await page.waitForSelector("body[data-ready='1']", { timeout: 60000 });
    await page.waitForTimeout(500);
    await page.screenshot({ path: join(out, "viewer_query.png") });
    result.query = await page.evaluate(() => ({
      frame: document.body.dataset.frame, search: window.location.search, overlay: document.querySelector("#overlay").value,
      upstairs: document.body.dataset.upstairs, warned: document.querySelector("#count-warned").textContent,
      labels: Array.from(document.querySelectorAll("#labels .label")).filter((l) => l.style.display !== "none").map((l) => l.textContent),
      contours: document.body.dataset.contours ?? "",
    }));
  }
  result.errors = errors;
  result.ok = first.n > 20 && result.agents_shown === expected && result.label0 !== result.label1 && result.changed && errors.length === 0;
} finally {
  await close();
  console.log(JSON.stringify(result));
  process.exit(result.ok ? 0 : 1);
}
