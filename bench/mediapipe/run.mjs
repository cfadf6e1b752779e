#!/usr/bin/env node
// run.mjs - MediaPipe Pose (full and lite) over a folder of PNG frames, in headless Chromium.
//
//   node run.mjs --frames DIR --out LANDMARKS.json [--models full,lite] [--fps 25] [--chromium /usr/bin/chromium]
//
// Serves page.html, page.js, the model files (node_modules/@mediapipe/pose) and the frames from a
// server of its own on 127.0.0.1 (nothing else is fetched), drives Chromium through playwright-core with
// a fresh profile and Chromium's background networking off, and runs each model over the frames
// (DIR/*.png in name order) as one video, frame i at time i / FPS.  Writes
//   {"mediapipe_pose": VERSION, "playwright_core": VERSION, "chromium": VERSION, "webgl": RENDERER,
//    "frames": [names], "width": W, "height": H,
//    "models": {"full": {"model_complexity": 1, "fps": F, "first_frame_ms": T0, "seconds": S, "frames_with_pose": N,
//                        "frames": [{"landmarks": [[x, y, z, visibility] x 33] | null, "ms": T}]}, "lite": {...}}}
// x, y in pixels of the frame (x right, y down); landmark order and left/right as BlazePose's
// (11/12 shoulders, 13/14 elbows, 15/16 wrists, 23/24 hips, 25/26 knees, 27/28 ankles; odd = "left").
// fps counts Pose.send() alone (the image already decoded) over every frame but the first, whose send
// also builds the graph (first_frame_ms).  Exit 0 on success, 2 on bad arguments,
// 3 when Chromium or the npm packages are missing, 1 on other failures.
import {createServer} from 'node:http';
import {mkdtempSync, readFileSync, readdirSync, rmSync, statSync, writeFileSync, existsSync} from 'node:fs';
import {tmpdir} from 'node:os';
import {dirname, extname, join, resolve, sep} from 'node:path';
import {fileURLToPath} from 'node:url';
import {createRequire} from 'node:module';

const HERE = dirname(fileURLToPath(import.meta.url));
const require = createRequire(import.meta.url);
const MODELS = {full: 1, lite: 0, heavy: 2};
const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

function usage(msg) {
  if (msg) console.error('run.mjs: ' + msg);
  console.error('usage: node run.mjs --frames DIR --out LANDMARKS.json [--models full,lite] [--fps 25] [--chromium PATH]');
  process.exit(2);
}

const args = {models: 'full,lite', chromium: '/usr/bin/chromium', fps: '25'};
for (let i = 2; i < process.argv.length; ++i) {
  const a = process.argv[i];
  if (a === '--help' || a === '-h') usage();
  if (!a.startsWith('--') || i + 1 >= process.argv.length) usage('bad argument ' + a);
  args[a.slice(2)] = process.argv[++i];
}
if (!args.frames || !args.out) usage('--frames and --out are needed');
const frameMs = 1000 / Number(args.fps);
if (!(frameMs > 0 && isFinite(frameMs))) usage('bad --fps ' + args.fps);
const models = args.models.split(',').filter(Boolean);
for (const m of models) if (!(m in MODELS)) usage('unknown model ' + m + ' (full, lite, heavy)');
if (!existsSync(args.chromium)) {
  console.error('run.mjs: no Chromium at ' + args.chromium + ' (Debian: apt-get install chromium)');
  process.exit(3);
}
let chromium, mpDir;
try {
  ({chromium} = await import('playwright-core'));
  mpDir = dirname(require.resolve('@mediapipe/pose/package.json'));
} catch (e) {
  console.error('run.mjs: the npm packages are missing (npm install in ' + HERE + '): ' + e.message);
  process.exit(3);
}
const framesDir = resolve(args.frames);
const names = readdirSync(framesDir).filter((n) => n.toLowerCase().endsWith('.png')).sort();
if (!names.length) usage('no .png frames in ' + framesDir);

const TYPES = {'.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm', '.png': 'image/png',
  '.json': 'application/json'};
function inside(root, rel) {
  const p = resolve(root, '.' + sep + decodeURIComponent(rel));
  return p === root || p.startsWith(root + sep) ? p : null;
}
const server = createServer((req, res) => {
  const url = new URL(req.url, 'http://127.0.0.1');
  let file = null;
  if (url.pathname === '/' || url.pathname === '/page.html') file = join(HERE, 'page.html');
  else if (url.pathname === '/page.js') file = join(HERE, 'page.js');
  else if (url.pathname.startsWith('/mp/')) file = inside(mpDir, url.pathname.slice(4));
  else if (url.pathname.startsWith('/frames/')) file = inside(framesDir, url.pathname.slice(8));
  if (!file || !existsSync(file) || !statSync(file).isFile()) {
    res.writeHead(404);
    res.end();
    return;
  }
  res.writeHead(200, {'Content-Type': TYPES[extname(file)] || 'application/octet-stream', 'Cache-Control': 'no-store'});
  res.end(readFileSync(file));
});
await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
const base = 'http://127.0.0.1:' + server.address().port;

const profile = mkdtempSync(join(tmpdir(), 'silo-mp-chromium-'));
let context;
let status = 0;
try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath: args.chromium, headless: true, args: CHROMIUM_ARGS,
  });
  const browserVersion = context.browser() ? context.browser().version() : null;
  const page = context.pages()[0] || await context.newPage();
  // Only our own server: anything else the page asks for is refused (and reported).
  const foreign = new Set();
  await page.route('**/*', (route) => {
    const u = route.request().url();
    if (u.startsWith(base + '/') || u.startsWith('data:') || u.startsWith('blob:')) return route.continue();
    foreign.add(u.split('?')[0]);
    return route.abort();
  });
  page.on('console', (m) => { if (m.type() === 'error') console.error('page: ' + m.text()); });
  page.on('pageerror', (e) => console.error('page error: ' + e.message));
  await page.goto(base + '/page.html');
  const webgl = await page.evaluate(() => {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) return null;
    const ext = gl.getExtension('WEBGL_debug_renderer_info');
    return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
  });
  const uaVersion = await page.evaluate(() => navigator.userAgent.match(/Chrome\/([\d.]+)/)?.[1] ?? null);
  const out = {
    mediapipe_pose: JSON.parse(readFileSync(join(mpDir, 'package.json'), 'utf8')).version,
    playwright_core: JSON.parse(readFileSync(join(dirname(require.resolve('playwright-core/package.json')), 'package.json'), 'utf8')).version,
    chromium: browserVersion || uaVersion, webgl, frames: names, width: 0, height: 0, models: {},
  };
  const urls = names.map((n) => '/frames/' + encodeURIComponent(n));
  for (const m of models) {
    const r = await page.evaluate(async ([c, u, f]) => window.runPose(c, u, f), [MODELS[m], urls, frameMs]);
    const ms = r.frames.slice(1).reduce((s, f) => s + f.ms, 0);
    const found = r.frames.filter((f) => f.landmarks).length;
    out.width = r.width;
    out.height = r.height;
    out.models[m] = {model_complexity: MODELS[m], fps: ms > 0 ? (r.frames.length - 1) / (ms / 1000) : 0,
      first_frame_ms: r.frames[0].ms, seconds: r.seconds,
      frames_with_pose: found, frames: r.frames};
    console.error(`run.mjs: ${m}: ${found}/${r.frames.length} frames with a pose, ${out.models[m].fps.toFixed(2)} frames/s`);
    await page.reload();
  }
  if (foreign.size) console.error('run.mjs: refused requests outside the local server: ' + [...foreign].join(', '));
  writeFileSync(args.out, JSON.stringify(out));
} catch (e) {
  console.error('run.mjs: ' + (e && e.stack || e));
  status = 1;
} finally {
  if (context) await context.close().catch(() => {});
  server.close();
  rmSync(profile, {recursive: true, force: true});
}
process.exit(status);
