// The replay pages in a real browser: Debian's chromium, headless, software rendering,
// the network cut off, each page loaded from file://. Run by ../run-browser-tests, which
// writes the pages and names them in REPLAY_PAGES (a file with one `name path` a line).
//
// Each page: no console error and no request but the page itself; the canvas is drawn;
// the robot's and the obstacles' colours are at the pixels where the page's camera
// projects them (the projection is computed here, from the camera's matrices); the chosen
// points and their ellipsoids show over the meshes; the first and the last frames differ
// where the arm moved; the slider moves the arm; while playing, a frame (counted by the
// page's own counter) costs each thread of the browser's processes at most 1/30 s of CPU
// time, and all of them at most CORES/30 s; and, when nothing else kept the machine busy
// meanwhile, the page's counter drew at least 30 frames a second.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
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
// The page must draw at least this many frames per second (issue 18) on this machine,
// which has CORES cores (2 here and in CI).
const MIN_FPS = 30;
const CORES = os.availableParallelism();
// Pages that do not meet the frame budget yet: their check runs and is reported as a
// TODO (node:test), not as a pass.
const KNOWN_SLOW = {};
// A projected point this close to the canvas's edge is not checked [px].
const EDGE = 3;

const pages = fs.readFileSync(process.env.REPLAY_PAGES, 'utf8')
  .split('\n').filter((l) => l.trim()).map((l) => {
    const [name, file] = l.trim().split(/\s+/);
    return { name, file: path.resolve(file) };
  });

let browser;
let context;
let cdp;
before(async () => {
  // A fresh profile in a temporary directory (playwright's default for launch).
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: FLAGS,
  });
  context = await browser.newContext({ viewport: VIEWPORT });
  cdp = await browser.newBrowserCDPSession();
});
after(async () => {
  await browser?.close();
});

// CPU time [s] used so far by each of the browser's processes (browser, renderer, GPU
// where SwiftShader draws, utilities), by process id; and, where /proc lists them
// (Linux), by each of their threads, by thread id.
async function browserCpuTimes() {
  const { processInfo } = await cdp.send('SystemInfo.getProcessInfo');
  const processes = new Map(processInfo.map((p) => [p.id, { type: p.type, cpu: p.cpuTime }]));
  const threads = new Map();
  for (const [pid, p] of processes) {
    for (const [tid, t] of threadCpuTimes(pid)) threads.set(tid, { type: `${p.type} thread ${t.name}`, cpu: t.cpu });
  }
  return { processes, threads };
}

// Clock ticks a second, the unit of /proc's utime and stime (sysconf(_SC_CLK_TCK)).
let clockTicks;
// The CPU time [s] (user + system) used so far by each thread of process pid, by thread
// id, from /proc/PID/task/TID/stat (proc(5): after the name in parentheses, which may
// hold spaces, the 12th and 13th fields are utime and stime). Empty where /proc is not.
function threadCpuTimes(pid) {
  const tasks = `/proc/${pid}/task`;
  const threads = new Map();
  if (!fs.existsSync(tasks)) return threads;
  clockTicks ??= Number(execFileSync('getconf', ['CLK_TCK'], { encoding: 'utf8' }).trim());
  for (const tid of fs.readdirSync(tasks)) {
    let stat;
    try {
      stat = fs.readFileSync(`${tasks}/${tid}/stat`, 'utf8');
    } catch {
      continue; // the thread ended between the listing and the read
    }
    const close = stat.lastIndexOf(')');
    const name = stat.slice(stat.indexOf('(') + 1, close);
    const fields = stat.slice(close + 2).split(' ');
    threads.set(Number(tid), { name, cpu: (Number(fields[11]) + Number(fields[12])) / clockTicks });
  }
  return threads;
}

// The CPU time [s] the machine's cores have spent busy so far, summed over cores, and the
// part of it stolen: from the first line of /proc/stat (proc(5): user, nice, system,
// idle, iowait, irq, softirq, steal, in clock ticks), all but idle and iowait; steal,
// time the hypervisor gave to other machines, counts as busy (the page could not have
// it). null where /proc/stat is not.
function machineBusy() {
  if (!fs.existsSync('/proc/stat')) return null;
  clockTicks ??= Number(execFileSync('getconf', ['CLK_TCK'], { encoding: 'utf8' }).trim());
  const [user, nice, system, , , irq, softirq, steal] = fs.readFileSync('/proc/stat', 'utf8')
    .split('\n')[0].trim().split(/\s+/).slice(1).map(Number);
  return { busy: (user + nice + system + irq + softirq + (steal || 0)) / clockTicks, steal: (steal || 0) / clockTicks };
}

// The machine counts as idle during a window when the processes other than the browser
// and this test used at most this many cores on average [-]: a tenth of a core, 5 % of
// the 2-core machine, a fifth of the margin a 40-frames/s page has over MIN_FPS.
const IDLE_CORES = 0.1;

// CPU time [ms] per frame over a window, from two readings of one map of browserCpuTimes
// (a thread or process seen only at the end counts from zero).
function perFrame(before, after, frames) {
  return [...after].map(([id, p]) => ({ type: p.type, ms: 1000 * (p.cpu - (before.get(id)?.cpu ?? 0)) / frames }));
}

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
// The chosen point's marker (0x80103c): red and blue both well above green, which the
// robot (blue below green), the obstacles (red below green) and the background (equal)
// are not.
const isPoint = ([r, g, b]) => r - g > 60 && b - g > 20;

// Pixels per metre at world point p (the perspective's vertical focal length over depth).
function pixelsPerMetre(cam, p) {
  const clip = transform(cam.projection, transform(cam.view, p));
  return cam.projection[5] / clip[3] * cam.height / 2;
}

async function shoot(page) {
  return PNG.sync.read(await page.locator('#view canvas').screenshot());
}

async function setToggles(page, on) {
  for (const [name, value] of Object.entries(on)) {
    await page.locator('#show-' + name).setChecked(value);
  }
}

// A sweep's page (data.cloud): under each metric, the pixel at every shown sample's
// projected position has the colour of a sample drawn there. Points are squares of
// pointSize px, so the pixel holds the colour of one of the samples whose projected
// centre is within pointSize/2 px of the pixel's centre (the nearest of them, by depth),
// plus 1 px for rounding; colours pass sRGB -> linear -> sRGB through three.js, within
// COLOUR_TOLERANCE of 255 per channel (1 for 8-bit rounding each way, and a margin).
// The legend names the range, and switching the metric recolours the points.
const COLOUR_TOLERANCE = 3;
async function checkCloud(page, name) {
  await setToggles(page, { meshes: false, collision: false, frames: false, ellipsoids: false, obstacles: false, samples: true });
  const api = await page.evaluate(() => ({ metrics: window.replay.cloud.metrics(), size: window.replay.cloud.pointSize }));
  const cam = await page.evaluate(() => window.replay.camera());
  const reach = api.size / 2 + 1;
  const shots = [];
  for (let k = 0; k < api.metrics.length; k++) {
    await page.evaluate((m) => window.replay.cloud.select(m), k);
    await page.waitForTimeout(100);
    const png = await shoot(page);
    const tracks = await page.evaluate(() => window.replay.cloud.tracks());
    // Every shown sample of every track: its projected centre (unrounded) and colour.
    const all = [];
    for (const t of tracks) {
      for (let i = 0; 3 * i < t.positions.length; i++) {
        const clip = transform(cam.projection, transform(cam.view, t.positions.slice(3 * i, 3 * i + 3)));
        if (clip[3] <= 0) continue;
        all.push({
          x: (clip[0] / clip[3] + 1) / 2 * cam.width,
          y: (1 - clip[1] / clip[3]) / 2 * cam.height,
          rgb: t.colors.slice(3 * i, 3 * i + 3),
        });
      }
    }
    // A grid of buckets of `reach` px, to find the samples near a pixel.
    const buckets = new Map();
    const key = (bx, by) => bx + ',' + by;
    for (const s of all) {
      const k2 = key(Math.floor(s.x / reach), Math.floor(s.y / reach));
      if (!buckets.has(k2)) buckets.set(k2, []);
      buckets.get(k2).push(s);
    }
    const close = (a, b) => a.every((c, j) => Math.abs(c - b[j]) <= COLOUR_TOLERANCE);
    const bad = [];
    let checked = 0;
    for (const s of all) {
      if (s.x < EDGE || s.y < EDGE || s.x > cam.width - EDGE || s.y > cam.height - EDGE) continue;
      const px = [Math.floor(s.x), Math.floor(s.y)];
      const got = pixel(png, px);
      const [bx, by] = [Math.floor(s.x / reach), Math.floor(s.y / reach)];
      let ok = false;
      for (let dy = -1; dy <= 1 && !ok; dy++) {
        for (let dx = -1; dx <= 1 && !ok; dx++) {
          for (const o of buckets.get(key(bx + dx, by + dy)) || []) {
            if (Math.abs(o.x - (px[0] + 0.5)) <= reach && Math.abs(o.y - (px[1] + 0.5)) <= reach && close(o.rgb, got)) { ok = true; break; }
          }
        }
      }
      checked++;
      if (!ok) bad.push([px, got, s.rgb]);
    }
    assert.ok(checked > 0, `${name}: no sample is on the canvas`);
    assert.deepEqual(bad.slice(0, 5), [], `${name}: ${bad.length} of ${checked} samples lack their colour under ${api.metrics[k]}`);
    const distinct = new Set(all.map((s) => s.rgb.join(','))).size;
    console.log(`# ${name}: ${api.metrics[k]}: ${checked} samples on the canvas, each pixel a sample's colour (${distinct} colours)`);
    // The legend: the metric's range (numbers) or no/yes (flags), unless no sample has it.
    const legend = await page.evaluate(() => ({
      lo: document.getElementById('cloud-lo').textContent,
      hi: document.getElementById('cloud-hi').textContent,
      metric: document.getElementById('metric').selectedOptions[0].textContent,
    }));
    assert.equal(legend.metric, api.metrics[k], 'the selector shows the metric');
    const m = (await page.evaluate(() => window.replay.data.cloud.metrics))[k];
    if (m.flag) assert.deepEqual([legend.lo, legend.hi], ['no', 'yes']);
    else if (m.range) assert.ok(legend.lo !== '' && legend.hi !== '', 'the colour bar has its ends');
    shots.push({ png, colors: tracks.map((t) => t.colors.join(',')).join(';') });
  }
  // Two metrics that colour the samples differently draw different pixels.
  for (let k = 1; k < shots.length; k++) {
    if (shots[k].colors === shots[0].colors) continue;
    assert.ok(!shots[k].png.data.equals(shots[0].png.data), `${name}: ${api.metrics[k]} and ${api.metrics[0]} draw the same pixels`);
  }
  // Shown again for the frame budget (which plays the page with everything on).
  await setToggles(page, { meshes: true, obstacles: true, samples: true });
}

const budget = new Map();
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
    // The page draws only when its view changed (web/replay.js): once when it opens.
    await page.waitForFunction(() => window.replay && window.replay.rendered() >= 1);
    const data = await page.evaluate(() => window.replay.data);
    const count = data.frames.count;

    // No network: the only request is the page, and it loaded no resource.
    assert.deepEqual(requests, [url], 'requests');
    const resources = await page.evaluate(() => performance.getEntriesByType('resource').map((e) => e.name));
    assert.deepEqual(resources, [], 'resources');

    // The canvas is drawn: beyond the background, more than 1 % of its pixels. (A
    // sweep's samples are hidden until their own check: they can lie in front of the
    // robot's and the obstacles' probes.)
    if (data.cloud) await setToggles(page, { samples: false });
    await setToggles(page, { meshes: true, collision: false, frames: false, ellipsoids: false, obstacles: true });
    await page.evaluate(() => window.replay.pause());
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

    // The chosen points show over the meshes: the marker's colour at each projected
    // point (ellipsoids off), and turning the ellipsoids on changes a pixel within 1 px of
    // it (drawn over the marker and the links; 1 px because a flat ellipsoid, an
    // untargeted axis, can be thinner than a pixel) when the ellipsoid spans 2 px or more.
    for (const p of probes0.points) {
      const px = project(cam, p.at);
      if (!px) continue;
      assert.ok(isPoint(pixel(robotOnly, px)), `chosen point's marker at ${px}: ${pixel(robotOnly, px)}`);
    }
    if (probes0.points.length) {
      await setToggles(page, { ellipsoids: true });
      await page.waitForTimeout(100);
      const withEllipsoids = await shoot(page);
      const shown = await page.evaluate(() => window.replay.probes().points);
      for (const p of shown) {
        const px = project(cam, p.at);
        const span = p.semiAxis * (px ? pixelsPerMetre(cam, p.at) : 0);
        if (!px || span < 2) continue;
        let changed = false;
        for (let dy = -1; dy <= 1; dy++) {
          for (let dx = -1; dx <= 1; dx++) {
            const q = [px[0] + dx, px[1] + dy];
            const [u, v] = [pixel(robotOnly, q), pixel(withEllipsoids, q)];
            changed ||= u.some((c, k) => c !== v[k]);
          }
        }
        assert.ok(changed, `the ellipsoid (${span.toFixed(1)} px) does not show at ${px}`);
      }
      console.log(`# ${name}: chosen points' ellipsoids span ${shown.map((p) => (p.semiAxis * pixelsPerMetre(cam, p.at)).toFixed(1)).join(', ')} px`);
      await setToggles(page, { ellipsoids: false });
    }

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

    // The first and last frames differ where the arm moved: if some point inside the
    // robot moved on the canvas (by a pixel or more), some pixel changed within NEAR px
    // of where it was or went (a link's edge is at most its projected size away; NEAR is
    // the thinnest shipped link's, 0.02 m, at the planar view's scale, and a margin).
    const NEAR = 20;
    await setToggles(page, { obstacles: false });
    await page.evaluate(() => window.replay.setFrame(0));
    await page.waitForTimeout(100);
    const a = await shoot(page);
    await page.evaluate((k) => window.replay.setFrame(k), count - 1);
    await page.waitForTimeout(100);
    const b = await shoot(page);
    const probes1 = await page.evaluate(() => window.replay.probes());
    // Pixels within NEAR of a moved point, then the changed ones among them.
    const nearMoved = new Uint8Array(a.width * a.height);
    let most = 0;
    let moved = 0;
    for (let i = 0; i < probes0.robot.length; i++) {
      const p0 = project(cam, probes0.robot[i]);
      const p1 = project(cam, probes1.robot[i]);
      if (!p0 || !p1) continue;
      const d = Math.hypot(p1[0] - p0[0], p1[1] - p0[1]);
      most = Math.max(most, d);
      if (d < 1) continue;
      moved++;
      for (const [px, py] of [p0, p1]) {
        for (let y = Math.max(0, py - NEAR); y <= Math.min(a.height - 1, py + NEAR); y++) {
          nearMoved.fill(1, y * a.width + Math.max(0, px - NEAR), y * a.width + Math.min(a.width - 1, px + NEAR) + 1);
        }
      }
    }
    if (moved) {
      let near = 0;
      for (let i = 0; i < nearMoved.length; i++) {
        if (nearMoved[i] && (a.data[4 * i] !== b.data[4 * i] || a.data[4 * i + 1] !== b.data[4 * i + 1] || a.data[4 * i + 2] !== b.data[4 * i + 2])) near++;
      }
      assert.ok(near > 0, `the arm moved up to ${most.toFixed(1)} px but no pixel near it changed`);
    }
    console.log(`# ${name}: the arm moved up to ${most.toFixed(1)} px between the first and last frames`);

    // The slider moves the arm: End on the slider shows the last frame, Home the first.
    await page.evaluate(() => window.replay.setFrame(0));
    await page.locator('#time').focus();
    await page.keyboard.press('End');
    assert.equal(await page.evaluate(() => window.replay.frame()), count - 1, 'End on the slider');
    const viaSlider = await page.evaluate(() => window.replay.probes());
    assert.deepEqual(viaSlider.robot, probes1.robot, 'the slider shows the last frame\'s poses');
    await page.keyboard.press('Home');
    assert.equal(await page.evaluate(() => window.replay.frame()), 0, 'Home on the slider');

    if (data.cloud) await checkCloud(page, name);

    // Playing, everything shown, at 1x from the start, while the camera turns about the
    // scene (`replay.spin`, the orbit controls' auto-rotation: a new view each frame, so
    // that a page of one frame, `multipoint view`'s, draws too; the page draws only when
    // its view changed). The page's own counter gives the frames drawn; but this machine
    // is shared (CI's too: a hypervisor that steals time, other jobs), so the wall-clock
    // rate measures the load as much as the page, and it is checked only when the rest of
    // the machine was idle (`frame rate`, below). What is bounded in every run is the CPU
    // time a frame costs the browser, which works on it as a pipeline of threads: the
    // renderer's main thread runs the page's script and records the GL calls; in the GPU
    // process, SwiftShader's worker threads (one a core) rasterise in parallel and the
    // compositor thread composites. A thread runs one instruction stream, so MIN_FPS
    // frames a second need each thread's time per frame <= 1/MIN_FPS s, and, on CORES
    // cores, the sum over all threads <= CORES/MIN_FPS s. (A process is not one stream: in
    // four runs on the idle 2-core VM, the Panda's GPU process spent 19-34 ms of CPU a
    // frame, as two workers of 6-11 ms each beside a compositor of 3-5 ms, while the
    // page's counter showed 42-61 frames/s.) Contention only inflates CPU time (cache
    // misses), so the bounds err on the strict side. Where /proc does not list threads,
    // each process is held to the thread's bound, which is stricter. The window lasts
    // until FRAMES frames are drawn (or LONGEST ms): the times tick in 10 ms, a few ticks
    // over FRAMES frames is 1 ms per frame or less.
    const FRAMES = 40;
    const LONGEST = 8000;
    await setToggles(page, { meshes: true, obstacles: true, ellipsoids: true });
    await page.locator('#play').click();
    await page.evaluate(() => window.replay.spin(true));
    await page.waitForTimeout(300);
    const cpu0 = await browserCpuTimes();
    const busy0 = machineBusy();
    const self0 = process.cpuUsage();
    const drawn0 = await page.evaluate(() => window.replay.rendered());
    const t0 = Date.now();
    // At the run's end the page pauses and stops drawing (nothing changes): Play again
    // starts it over from its first frame.
    while (Date.now() - t0 < LONGEST && await page.evaluate(() => window.replay.rendered()) - drawn0 < FRAMES) {
      if (count > 1 && !await page.evaluate(() => window.replay.playing())) await page.locator('#play').click();
      await page.waitForTimeout(200);
    }
    const cpu1 = await browserCpuTimes();
    const busy1 = machineBusy();
    const self1 = process.cpuUsage(self0);
    const drawn1 = await page.evaluate(() => window.replay.rendered());
    const t1 = Date.now();
    const fps = await page.evaluate(() => window.replay.fps());
    const frame = await page.evaluate(() => window.replay.frame());
    await page.evaluate(() => window.replay.spin(false));
    const frames = drawn1 - drawn0;
    const perProcess = perFrame(cpu0.processes, cpu1.processes, frames);
    const perThread = perFrame(cpu0.threads, cpu1.threads, frames);
    const busiest = (perThread.length ? perThread : perProcess).reduce((a, b) => (b.ms > a.ms ? b : a));
    const total = perProcess.reduce((sum, p) => sum + p.ms, 0);
    // The frames a second the page drew by its own counter over the window, and the cores
    // the rest of the machine kept busy meanwhile (its busy time less the browser's and
    // this test's own).
    const seconds = (t1 - t0) / 1000;
    const rate = frames / seconds;
    const others = busy0 === null ? null
      : (busy1.busy - busy0.busy - total * frames / 1000 - (self1.user + self1.system) / 1e6) / seconds;
    const stolen = busy0 === null ? null : (busy1.steal - busy0.steal) / seconds;
    console.log(`# ${name}: ${count} frames; ${frames} drawn in ${seconds.toFixed(2)} s, ${rate.toFixed(1)} frames/s ` +
      `(other processes: ${others === null ? 'unknown' : `${others.toFixed(2)} cores, of which stolen by the hypervisor ${stolen.toFixed(2)}`}) ` +
      `(the page's counter: ${fps} frames/s); CPU per frame: ${total.toFixed(1)} ms in all, ` +
      perProcess.filter((p) => p.ms >= 0.5).map((p) => `${p.type} ${p.ms.toFixed(1)}`).join(', ') +
      (perThread.length
        ? '; the busiest threads: ' + perThread.sort((a, b) => b.ms - a.ms).slice(0, 4).map((t) => `${t.type} ${t.ms.toFixed(1)}`).join(', ')
        : ''));
    assert.ok(count === 1 || frame > 0, 'playing advances the frames');
    assert.ok(frames >= 10, `only ${frames} frames drawn in ${t1 - t0} ms`);
    assert.deepEqual(errors, [], 'console errors');
    await page.close();
    budget.set(name, { busiest, total, rate, others });
  });
  test(`frame budget ${name}`, { todo: KNOWN_SLOW[name] }, () => {
    const b = budget.get(name);
    assert.ok(b, 'the page was measured');
    const limit = 1000 / MIN_FPS;
    assert.ok(b.busiest.ms <= limit, `${b.busiest.type}: ${b.busiest.ms.toFixed(1)} ms per frame > ${limit.toFixed(1)} ms`);
    assert.ok(b.total <= CORES * limit, `all processes: ${b.total.toFixed(1)} ms per frame > ${(CORES * limit).toFixed(1)} ms`);
  });
  // The issue's own measure, the page's counter, where it measures the page: the CPU
  // bounds above are necessary for MIN_FPS, not sufficient (the threads of a frame wait on
  // one another: a page made to draw 9 times the pixels took 117 ms of CPU a frame, which
  // two cores could give 17 times a second, and drew 14).
  test(`frame rate ${name}`, { todo: KNOWN_SLOW[name] }, (t) => {
    const b = budget.get(name);
    assert.ok(b, 'the page was measured');
    if (b.others === null || b.others > IDLE_CORES) {
      t.skip(`other processes kept ${b.others === null ? 'an unknown share of' : b.others.toFixed(2)} cores busy (more than ${IDLE_CORES}): the rate measures them too`);
      return;
    }
    assert.ok(b.rate >= MIN_FPS, `${b.rate.toFixed(1)} frames/s < ${MIN_FPS}`);
  });
}
