// A vacuum trace chart on uPlot: kPa of every cup against cell time, with the
// recipe's thresholds as dashed lines and the trial's phases as bands.

import uPlot from "../vendor/uPlot.esm.js";

const cupColours = ["#1f5fbf", "#d1495b", "#2e9e44"];
const phaseColours = { attach: "rgba(31,95,191,0.10)", lift: "rgba(46,158,68,0.12)", move: "rgba(179,92,0,0.12)", place: "rgba(107,63,160,0.12)" };
const bandPhases = new Set(Object.keys(phaseColours));

export class TraceChart {
  /// `thresholds`: [{label, kpa, colour}]. The container gets the accessible name.
  constructor(container, { label = "Vacuum trace", height = 300, maxPoints = 20000 } = {}) {
    this.container = container;
    container.setAttribute("role", "img");
    container.setAttribute("aria-label", label);
    container.classList.add("chart");
    this.maxPoints = maxPoints;
    this.thresholds = [];
    this.phases = [];
    this.data = [[], [], [], []];
    this.dirty = false;
    this.framesDrawn = 0;
    const width = Math.max(320, container.clientWidth || 800);
    this.plot = new uPlot(
      {
        width,
        height,
        scales: { x: { time: false }, kpa: { range: (u, min, max) => [0, Math.max(80, max)] } },
        axes: [{ label: "cell time (s)" }, { scale: "kpa", label: "vacuum (kPa)" }],
        legend: { live: false },
        cursor: { drag: { x: false, y: false } },
        series: [
          {},
          ...cupColours.map((stroke, i) => ({ label: `cup ${i + 1}`, stroke, width: 1.5, scale: "kpa", points: { show: false } })),
        ],
        hooks: {
          drawClear: [(u) => this.drawPhases(u)],
          draw: [(u) => this.drawThresholds(u)],
        },
      },
      this.data,
      container,
    );
    this.resize = new ResizeObserver(() => {
      const w = Math.max(320, container.clientWidth);
      if (Math.abs(w - this.plot.width) > 4) this.plot.setSize({ width: w, height });
    });
    this.resize.observe(container);
    const tick = () => {
      if (this.dirty) {
        this.dirty = false;
        this.plot.setData(this.data);
        this.framesDrawn++;
      }
      this.raf = requestAnimationFrame(tick);
    };
    this.raf = requestAnimationFrame(tick);
  }

  setThresholds(thresholds) {
    this.thresholds = thresholds;
    this.dirty = true;
  }

  /// Phases as [{phase, start_s, end_s}] in cell time.
  setPhases(phases) {
    this.phases = phases.filter((p) => bandPhases.has(p.phase));
    this.dirty = true;
  }

  reset() {
    this.data = [[], [], [], []];
    this.phases = [];
    this.dirty = true;
  }

  /// Whole traces: x and one array per cup.
  setTraces(x, cups) {
    this.data = [x, ...cups];
    this.dirty = true;
  }

  /// Appends a live frame's cups ({cup, t0_s, dt_s, kpa}).
  append(cups) {
    const first = cups.find((c) => c.cup === 0) || cups[0];
    if (!first) return;
    const n = first.kpa.length;
    for (let i = 0; i < n; i++) this.data[0].push(first.t0_s + i * first.dt_s);
    for (let c = 0; c < 3; c++) {
      const cup = cups.find((k) => k.cup === c);
      for (let i = 0; i < n; i++) this.data[c + 1].push(cup && i < cup.kpa.length ? cup.kpa[i] : null);
    }
    const excess = this.data[0].length - this.maxPoints;
    if (excess > 0) this.data = this.data.map((series) => series.slice(excess));
    this.container.dataset.samples = String(this.data[0].length);
    this.dirty = true;
  }

  drawPhases(u) {
    const { ctx } = u;
    const { top, height } = u.bbox;
    ctx.save();
    ctx.font = `${11 * devicePixelRatio}px sans-serif`;
    for (const p of this.phases) {
      const x0 = u.valToPos(p.start_s, "x", true);
      const x1 = u.valToPos(p.end_s, "x", true);
      if (!Number.isFinite(x0) || !Number.isFinite(x1) || x1 <= x0) continue;
      ctx.fillStyle = phaseColours[p.phase];
      ctx.fillRect(x0, top, x1 - x0, height);
      ctx.fillStyle = "#333";
      ctx.fillText(p.phase, x0 + 3, top + 12 * devicePixelRatio);
    }
    ctx.restore();
  }

  drawThresholds(u) {
    const { ctx } = u;
    const { left, width } = u.bbox;
    ctx.save();
    ctx.setLineDash([6 * devicePixelRatio, 4 * devicePixelRatio]);
    ctx.lineWidth = devicePixelRatio;
    ctx.font = `${11 * devicePixelRatio}px sans-serif`;
    for (const [i, t] of this.thresholds.entries()) {
      const y = u.valToPos(t.kpa, "kpa", true);
      ctx.strokeStyle = t.colour;
      ctx.beginPath();
      ctx.moveTo(left, y);
      ctx.lineTo(left + width, y);
      ctx.stroke();
      ctx.fillStyle = t.colour;
      // Alternate ends, so that close thresholds keep readable labels.
      ctx.textAlign = i % 2 ? "left" : "right";
      ctx.fillText(`${t.label} ${t.kpa} kPa`, i % 2 ? left + 4 : left + width - 4, y - 3);
    }
    ctx.restore();
  }

  destroy() {
    cancelAnimationFrame(this.raf);
    this.resize.disconnect();
    this.plot.destroy();
  }
}

/// The thresholds of a recipe's signals, in kPa.
export function recipeThresholds(recipe) {
  const s = recipe?.signals || {};
  const out = [];
  if (s.seal_pa !== undefined) out.push({ label: "seal", kpa: s.seal_pa / 1000, colour: "#1e7b34" });
  if (s.part_present_pa !== undefined) out.push({ label: "part present", kpa: s.part_present_pa / 1000, colour: "#b35c00" });
  return out;
}
