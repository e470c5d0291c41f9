// One picture of the viewer (issue 34): node tests/screenshot.mjs URL QUERY OUT.png
// opens URL + QUERY (a view state: frame, camera, overlay) in headless Chromium
// at 1000 x 700, waits until that frame is drawn, saves the screenshot and
// prints {frame, errors} as JSON (errors: uncaught page errors and console errors).
import { launch } from "./chromium.mjs";

const [url, query, out] = process.argv.slice(2);
const { ctx, close } = await launch();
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
  await close();
  console.log(JSON.stringify(result));
}
