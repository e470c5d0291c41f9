// Viewer frame-rate probe: node tests/fps.mjs URL  -> JSON {fps_playing, ms_per_frame_switch, particles}
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [url] = process.argv.slice(2);
const profile = mkdtempSync(join(tmpdir(), "fc-chromium-"));
const ctx = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", headless: true,
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
  viewport: { width: 1280, height: 800 },
});
try {
  const page = ctx.pages()[0] ?? (await ctx.newPage());
  await page.goto(url);
  await page.waitForSelector("body[data-ready='1']", { timeout: 60000 });
  const res = await page.evaluate(async () => {
    const s = document.querySelector("#scrub");
    const n = Number(s.max);
    const t0 = performance.now();
    let load = 0, render = 0;
    for (let i = 1; i <= n; i++) {
      s.value = String(i); s.dispatchEvent(new Event("input"));
      while (document.body.dataset.rendered !== String(i)) await new Promise((r) => setTimeout(r, 1));
      load += Number(document.body.dataset.loadMs); render += Number(document.body.dataset.renderMs);
    }
    const switchMs = (performance.now() - t0) / n;
    return { ms_per_frame_switch: switchMs, fps_switch: 1000 / switchMs, load_ms: load / n, render_ms: render / n, particles: Number(document.querySelector("#count-water").textContent) };
  });
  console.log(JSON.stringify(res));
} finally {
  await ctx.close();
  rmSync(profile, { recursive: true, force: true });
}
