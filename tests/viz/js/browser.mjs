// test_viz_browser: `sylva view OUT` in Debian's headless chromium, driven by playwright-core.
// node browser.mjs SYLVA OUT SHOTS_DIR -> one JSON line: what rendered and what each toggle changed.
import { spawn } from 'node:child_process';
import { chromium } from 'playwright-core';

const [sylva, out, shots] = process.argv.slice(2);
const server = spawn(sylva, ['view', out, '--port', '0'], { stdio: ['ignore', 'pipe', 'pipe'] });
let log = '';
const url = await new Promise((resolve, reject) => {
  const timer = setTimeout(() => reject(new Error('sylva view printed no address: ' + log)), 30000);
  server.stdout.on('data', (d) => { log += d; const m = /http:\/\/127\.0\.0\.1:\d+\//.exec(log); if (m) { clearTimeout(timer); resolve(m[0]); } });
  server.stderr.on('data', (d) => { log += d; });
  server.on('exit', (code) => reject(new Error(`sylva view exited ${code}: ${log}`)));
});

const result = { url };
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1000, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(url);
  await page.waitForFunction(() => document.body.dataset.ready, null, { timeout: 60000 });
  result.ready = await page.evaluate(() => document.body.dataset.ready);
  result.status = await page.evaluate(() => document.getElementById('status').textContent);
  // Pixels of the WebGL canvas that differ from the clear colour (#18181c), and a colour signature.
  const sample = () => page.evaluate(() => {
    const src = document.querySelector('#view canvas');
    const c = document.createElement('canvas');
    c.width = src.width, c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let lit = 0, sum = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (Math.abs(d[i] - 0x18) + Math.abs(d[i + 1] - 0x18) + Math.abs(d[i + 2] - 0x1c) > 12) ++lit;
      sum += d[i] * 3 + d[i + 1] * 5 + d[i + 2] * 7;
    }
    return { lit, sum, pixels: d.length / 4 };
  });
  result.initial = await sample();
  await page.screenshot({ path: `${shots}/viewer.png` });
  const toggle = async (id) => { await page.click('#' + id); await page.waitForTimeout(200); return sample(); };
  result.points_off = await toggle('layer-points');
  result.grid_off = await toggle('layer-grid');
  await page.screenshot({ path: `${shots}/viewer_trajectory_only.png` });
  result.points_on = await toggle('layer-points');
  await page.selectOption('#colour-by', 'height');
  await page.waitForTimeout(200);
  result.height_colours = await sample();
  await page.screenshot({ path: `${shots}/viewer_height.png` });
  result.toggles = await page.evaluate(() => [...document.querySelectorAll('#panel input')].map((e) => ({ id: e.id, disabled: e.disabled })));
  result.errors = errors;
} finally {
  await browser.close();
}
server.kill('SIGINT');
result.server_exit = await new Promise((resolve) => server.on('exit', (code, signal) => resolve(code ?? signal)));
result.server_log = log;
console.log(JSON.stringify(result));
