// node screenshot.mjs PAGE.html OUT.png: the page at its last frame, in headless chromium
// with the network cut off (the flags of replay.test.mjs).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const [page, out] = process.argv.slice(2);
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'replay-shot-'));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run', '--host-resolver-rules=MAP * ~NOTFOUND'],
  viewport: { width: 1100, height: 640 },
});
try {
  const tab = await context.newPage();
  await tab.goto('file://' + path.resolve(page));
  await tab.waitForFunction(() => window.replay && window.replay.rendered() >= 1);
  await tab.evaluate(() => window.replay.setFrame(window.replay.frameCount - 1));
  await tab.waitForTimeout(300);
  await tab.screenshot({ path: out });
} finally {
  await context.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
