// The headless Chromium of the viewer's browser scripts (browser.mjs,
// screenshot.mjs): Debian's Chromium (or $CHROMIUM) through playwright-core,
// software GL (SwiftShader), 1000 x 700, a throw-away profile.
import { chromium } from "playwright-core";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";

/** Launch it; returns the context and `close()`, which also removes the profile. */
export async function launch() {
  const profile = mkdtempSync(join(tmpdir(), "fc-chromium-"));
  const ctx = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
    headless: true,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
    viewport: { width: 1000, height: 700 },
  });
  const close = async () => {
    await ctx.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { ctx, close };
}
