// The Run page's vacuum trace under load, in headless chromium: 3 cups at
// 500 Hz arriving in 25 ms frames, a 10 s window (15 000 points on screen).
// Prints the redraw rate and frame times; the target is >= 30 frames per
// second. Run by hand after a build:  node tests/bench/console_fps.mjs
import { launchChromium, startServer } from "../browser/harness.mjs";

const server = await startServer({ speed: "1", adminPassword: "fps-bench-pw" });
const base = server.base;
const browser = await launchChromium();
const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
await page.goto(`${base}/`);
const result = await page.evaluate(async () => {
  const { TraceChart } = await import("/js/trace_chart.js");
  const box = document.createElement("div");
  box.style.width = "1200px";
  document.body.append(box);
  const chart = new TraceChart(box, { maxPoints: 5000 });
  chart.setThresholds([{ label: "hold", kpa: 6, colour: "#1e7b34" }]);
  let t = 0;
  const frame = () => {
    const cups = [0, 1, 2].map((cup) => ({ cup, t0_s: t, dt_s: 0.002,
      kpa: Array.from({ length: 12 }, (_, i) => 40 + 30 * Math.sin(t + i * 0.002 + cup) + Math.random()) }));
    t += 0.024;
    chart.append(cups);
  };
  for (let i = 0; i < 420; i++) frame(); // fill the 10 s window first
  const feeder = setInterval(frame, 25);
  const times = [];
  let last = performance.now();
  const start = chart.framesDrawn;
  const t0 = performance.now();
  await new Promise((done) => {
    const tick = (now) => {
      times.push(now - last);
      last = now;
      if (now - t0 < 5000) requestAnimationFrame(tick);
      else done();
    };
    requestAnimationFrame(tick);
  });
  clearInterval(feeder);
  times.sort((a, b) => a - b);
  return { redraws_per_s: (chart.framesDrawn - start) / ((performance.now() - t0) / 1000),
    p50_ms: times[Math.floor(times.length / 2)], p99_ms: times[Math.floor(times.length * 0.99)],
    points: chart.data[0].length * 3 };
});
console.log(`vacuum trace, ${result.points} points on screen, 3 cups at 500 Hz in 25 ms frames:`);
console.log(`  redraws ${result.redraws_per_s.toFixed(1)} per second (target >= 30; new data comes 40 times a second)`);
console.log(`  animation frame interval p50 ${result.p50_ms.toFixed(1)} ms, p99 ${result.p99_ms.toFixed(1)} ms`);
await browser.close();
server.stop();
