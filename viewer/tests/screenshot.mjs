// One picture of the viewer (issue 34): node tests/screenshot.mjs URL QUERY OUT.png
// opens URL + QUERY (a view state: frame, camera, overlay) in headless Chromium
// at 1000 x 700, waits until that frame is drawn, saves the screenshot and
// prints {frame, errors} as JSON (errors: uncaught page errors and console errors).
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

const [url, query, out] = process.argv.slice(2);
const profile = mkdtempSync(join(tmpdir(), "fc-chromium-"));
const ctx = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
  viewport: { width: 1000, height: 700 },
});
const result = { errors: [] };
try {
  const page = ctx.pages()[0] ?? (await ctx.newPage());
  page.on("pageerror", (e) => result.errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") result.errors.push(m.text()); });
  await page.goto(url + query);
  await page.waitForSelector("body[data-ready='1']", { timeout: 60000 });
  const frame = await page.evaluate(() => document.body.dataset.frame);
  await page.waitForSelector(`body[data-rendered='${frame}']`, { timeout: 60000 });
  await page.waitForTimeout(500);
  await page.screenshot({ path: out });
  result.frame = frame;
} finally {
  await ctx.close();
  rmSync(profile, { recursive: true, force: true });
  console.log(JSON.stringify(result));
}
