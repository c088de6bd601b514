// The replay pages in a real browser: Debian's chromium, headless, software rendering,
// the network cut off, each page loaded from file://. Run by ../run-browser-tests, which
// writes the pages and names them in REPLAY_PAGES (a file with one `name path` a line).
//
// Each page: no console error and no request but the page itself; the canvas is drawn;
// the robot's and the obstacles' colours are at the pixels where the page's camera
// projects them (the projection is computed here, from the camera's matrices); the first
// and the last frames differ where the arm moved; the slider moves the arm; the frame
// counter of the page reaches 30 frames per second while playing.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';

const FLAGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
  // Any host name fails to resolve: a page that reached for the network would fail.
  '--host-resolver-rules=MAP * ~NOTFOUND',
];
const VIEWPORT = { width: 1100, height: 720 };
// The page's own frame counter must reach this while playing (issue 18).
const MIN_FPS = 30;
// A projected point this close to the canvas's edge is not checked [px].
const EDGE = 3;

const pages = fs.readFileSync(process.env.REPLAY_PAGES, 'utf8')
  .split('\n').filter((l) => l.trim()).map((l) => {
    const [name, file] = l.trim().split(/\s+/);
    return { name, file: path.resolve(file) };
  });

let context;
let profile;
before(async () => {
  profile = fs.mkdtempSync(path.join(os.tmpdir(), 'replay-chromium-'));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: FLAGS,
    viewport: VIEWPORT,
  });
});
after(async () => {
  await context?.close();
  fs.rmSync(profile, { recursive: true, force: true });
});

// Column-major 4x4 times (x, y, z, 1).
function transform(m, p) {
  const [x, y, z] = p;
  return [0, 1, 2, 3].map((r) => m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r]);
}

// The pixel (in the canvas's screenshot) where the camera puts world point p, or null
// when it is behind the camera or off the canvas.
function project(cam, p) {
  const clip = transform(cam.projection, transform(cam.view, p));
  if (clip[3] <= 0) return null;
  const x = (clip[0] / clip[3] + 1) / 2 * cam.width;
  const y = (1 - clip[1] / clip[3]) / 2 * cam.height;
  if (x < EDGE || y < EDGE || x > cam.width - EDGE || y > cam.height - EDGE) return null;
  return [Math.floor(x), Math.floor(y)];
}

function pixel(png, [x, y]) {
  const i = (png.width * y + x) * 4;
  return [png.data[i], png.data[i + 1], png.data[i + 2]];
}

// The colour classes the page's palette keeps apart (web/replay.js COLOR): the robot is
// orange (red well above blue), the obstacles blue (blue well above red); shading scales
// the channels but keeps their order. 60 of 255 is a quarter of the range: the palette's
// red-blue gaps are 167 (robot) and 158 (obstacle), the background's is 2.
const isRobot = ([r, g, b]) => r - b > 60 && r >= g;
const isObstacle = ([r, , b]) => b - r > 60;

async function shoot(page) {
  return PNG.sync.read(await page.locator('#view canvas').screenshot());
}

async function setToggles(page, on) {
  for (const [name, value] of Object.entries(on)) {
    await page.locator('#show-' + name).setChecked(value);
  }
}

for (const { name, file } of pages) {
  test(`replay page ${name}`, async () => {
    const page = await context.newPage();
    const errors = [];
    const requests = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('request', (r) => requests.push(r.url()));
    const url = 'file://' + file;
    await page.goto(url);
    await page.waitForFunction(() => window.replay && window.replay.rendered() > 2);
    const data = await page.evaluate(() => window.replay.data);
    const count = data.frames.count;

    // No network: the only request is the page, and it loaded no resource.
    assert.deepEqual(requests, [url], 'requests');
    const resources = await page.evaluate(() => performance.getEntriesByType('resource').map((e) => e.name));
    assert.deepEqual(resources, [], 'resources');

    // The canvas is drawn: beyond the background, more than 1 % of its pixels.
    await setToggles(page, { meshes: true, collision: false, frames: false, ellipsoids: false, obstacles: true });
    await page.evaluate(() => window.replay.setFrame(0));
    await page.waitForTimeout(100);
    const first = await shoot(page);
    const bg = await page.evaluate(() => window.replay.colors.background);
    const bgRgb = [(bg >> 16) & 255, (bg >> 8) & 255, bg & 255];
    let drawn = 0;
    for (let i = 0; i < first.data.length; i += 4) {
      if (Math.abs(first.data[i] - bgRgb[0]) + Math.abs(first.data[i + 1] - bgRgb[1]) + Math.abs(first.data[i + 2] - bgRgb[2]) > 30) drawn++;
    }
    assert.ok(drawn > 0.01 * first.width * first.height, `canvas nearly blank: ${drawn} pixels drawn`);

    // The robot's colour where the camera projects points inside its visual shapes
    // (obstacles hidden: nothing else is drawn in front of the robot).
    const cam = await page.evaluate(() => window.replay.camera());
    assert.equal(cam.width, first.width, 'screenshot is the canvas at 1 CSS pixel per pixel');
    await setToggles(page, { obstacles: false });
    await page.waitForTimeout(100);
    const robotOnly = await shoot(page);
    const probes0 = await page.evaluate(() => window.replay.probes());
    const robotPixels = probes0.robot.map((p) => project(cam, p)).filter(Boolean);
    assert.ok(robotPixels.length > 0, 'some robot shape is on the canvas');
    const notRobot = robotPixels.filter((px) => !isRobot(pixel(robotOnly, px)));
    assert.deepEqual(notRobot.map((px) => [px, pixel(robotOnly, px)]), [], 'robot colour at its projected shapes');

    // The obstacles' colour at their projected centres (robot hidden).
    if (data.obstacles.length) {
      await setToggles(page, { meshes: false, obstacles: true });
      await page.waitForTimeout(100);
      const obstaclesOnly = await shoot(page);
      const px = probes0.obstacles.map((p) => project(cam, p)).filter(Boolean);
      assert.ok(px.length > 0, 'some obstacle is on the canvas');
      const bad = px.filter((p) => !isObstacle(pixel(obstaclesOnly, p)));
      assert.deepEqual(bad.map((p) => [p, pixel(obstaclesOnly, p)]), [], 'obstacle colour at its projected centre');
      await setToggles(page, { meshes: true });
    }

    // The first and last frames differ where the arm moved: around every robot point
    // that moved by more than 2 px on the canvas, the last frame's pixels differ.
    await setToggles(page, { obstacles: false });
    await page.evaluate(() => window.replay.setFrame(0));
    await page.waitForTimeout(100);
    const a = await shoot(page);
    await page.evaluate((k) => window.replay.setFrame(k), count - 1);
    await page.waitForTimeout(100);
    const b = await shoot(page);
    const probes1 = await page.evaluate(() => window.replay.probes());
    let moved = 0;
    for (let i = 0; i < probes0.robot.length; i++) {
      const p0 = project(cam, probes0.robot[i]);
      const p1 = project(cam, probes1.robot[i]);
      if (!p0 || !p1 || Math.hypot(p1[0] - p0[0], p1[1] - p0[1]) <= 2) continue;
      moved++;
      // Within the box spanned by the two positions, some pixel changed.
      let changed = 0;
      for (let y = Math.min(p0[1], p1[1]); y <= Math.max(p0[1], p1[1]); y++) {
        for (let x = Math.min(p0[0], p1[0]); x <= Math.max(p0[0], p1[0]); x++) {
          const u = pixel(a, [x, y]);
          const v = pixel(b, [x, y]);
          if (u.some((c, k) => c !== v[k])) changed++;
        }
      }
      assert.ok(changed > 0, `link probe ${i} moved ${p0} -> ${p1} but no pixel changed`);
    }
    if (count > 1 && data.links.length > 1) {
      assert.ok(moved > 0, 'the arm moved on the canvas between the first and the last frame');
    }

    // The slider moves the arm: End on the slider shows the last frame, Home the first.
    await page.evaluate(() => window.replay.setFrame(0));
    await page.locator('#time').focus();
    await page.keyboard.press('End');
    assert.equal(await page.evaluate(() => window.replay.frame()), count - 1, 'End on the slider');
    const viaSlider = await page.evaluate(() => window.replay.probes());
    assert.deepEqual(viaSlider.robot, probes1.robot, 'the slider shows the last frame\'s poses');
    await page.keyboard.press('Home');
    assert.equal(await page.evaluate(() => window.replay.frame()), 0, 'Home on the slider');

    // Playing: the page's own frame counter, everything shown, at 1x from the start.
    await setToggles(page, { meshes: true, obstacles: true, ellipsoids: true });
    await page.locator('#play').click();
    await page.waitForTimeout(2500);
    const fps = await page.evaluate(() => window.replay.fps());
    const frame = await page.evaluate(() => window.replay.frame());
    console.log(`# ${name}: ${count} frames, ${fps} frames/s while playing`);
    assert.ok(count === 1 || frame > 0, 'playing advances the frames');
    assert.ok(fps >= MIN_FPS, `${fps} frames/s < ${MIN_FPS}`);

    assert.deepEqual(errors, [], 'console errors');
    await page.close();
  });
}
