// replan view: draws the episodes embedded in #replan-data (format replan-view/1, docs/trace.md)
// as SVG, one panel per strategy, with a time slider. No network, no libraries.
"use strict";
(function () {
  const DATA = JSON.parse(document.getElementById("replan-data").textContent);
  const NS = "http://www.w3.org/2000/svg";
  const COL = {
    pillar: "#3c3c3c", obstacle: "#e68c1e", obstacleStatic: "#96704f", trail: "#e68c1e",
    robot: "#1e5ac8", robotTrail: "#1e5ac8", plan: "#00802b", oldPlan: "#9bbfa6",
    lidar: "#d0106e", replan: "#d21e28", failed: "#777777", goal: "#c000a0", collision: "#c0142a",
    keep: "#6a3d9a", replanBranch: "#00802b",
  };
  const map = DATA.map;
  const eps = DATA.episodes;
  const maxStep = Math.max(...eps.map((e) => e.robot.length - 1));
  const W = map.size[0], H = map.size[1], X0 = map.origin[0], Y0 = map.origin[1];
  const S = Math.max(W, H);
  const FS = S / 26;            // tick label size: about 18 px on a 25 m map in a 480 px panel
  const PAD_L = FS * 2.6, PAD_B = FS * 3.4, PAD_T = FS * 1.6, PAD_R = FS * 0.8;
  const fmt = (v, d) => (v === null || v === undefined ? "n/a" : Number(v).toFixed(d));

  function el(tag, attrs, parent) {
    const e = document.createElementNS(NS, tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function h(tag, attrs, text, parent) {
    const e = document.createElement(tag);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  // World y is up; SVG y is down: every point is drawn at (x, -y).
  const pts = (flat) => {
    let s = "";
    for (let i = 0; i + 1 < flat.length; i += 2) s += flat[i] + "," + (-flat[i + 1]) + " ";
    return s;
  };

  const app = document.getElementById("app");
  const header = h("header", {}, undefined, app);
  h("h1", {}, "Map " + map.label + ", seed " + DATA.seed + ": " + eps.map((e) => e.strategy).join(" vs "), header);
  h("div", { class: "sub" }, DATA.global + " + " + DATA.local + "; one step = " + DATA.control_dt_s +
    " s; " + eps.map((e) => e.strategy + ": " + e.outcome + " at step " + e.control_steps + ", NR " + e.nr).join("; "), header);

  const controls = h("div", { class: "controls" }, undefined, app);
  const playBtn = h("button", { id: "play", type: "button", title: "Space" }, "▶ Play", controls);
  const slider = h("input", { id: "slider", type: "range", min: "0", max: String(maxStep), value: "0", step: "1", "aria-label": "control step" }, undefined, controls);
  const stepLabel = h("span", { id: "step-label" }, "", controls);
  const speedLab = h("label", {}, "speed ", controls);
  const speed = h("select", { id: "speed" }, undefined, speedLab);
  for (const [v, t] of [["1", "1x (real time)"], ["2", "2x"], ["5", "5x"], ["0.5", "0.5x"]]) h("option", { value: v }, t, speed);
  const optLidar = h("input", { type: "checkbox", id: "opt-lidar", checked: "" }, undefined, h("label", {}, undefined, controls));
  optLidar.parentNode.appendChild(document.createTextNode(" lidar"));
  const optPlans = h("input", { type: "checkbox", id: "opt-plans", checked: "" }, undefined, h("label", {}, undefined, controls));
  optPlans.parentNode.appendChild(document.createTextNode(" earlier plans"));
  h("span", { class: "keys" }, "keys: ← → one step, Shift+← → ten, Space play/pause, Home/End", controls);

  const panelsDiv = h("div", { class: "panels" }, undefined, app);
  const panels = eps.map((ep, idx) => makePanel(ep, idx));

  // Timeline: one row per strategy, replans as ticks, the collision and the end marked.
  const tl = h("div", { class: "timeline" }, undefined, app);
  const rowH = 26, tlRight = 120;
  const tlW = Math.max(600, tl.clientWidth - 28);
  const tlLeft = Math.min(tlW * 0.3, 16 + 7.6 * Math.max(...eps.map((e) => e.strategy.length)));
  const tlSvg = el("svg", { id: "timeline", viewBox: "0 0 " + tlW + " " + (rowH * eps.length + 22) }, tl);
  tlSvg.style.height = (rowH * eps.length + 22) + "px";
  const tx = (k) => tlLeft + (k / Math.max(1, maxStep)) * (tlW - tlLeft - tlRight);
  eps.forEach((ep, i) => {
    const y = 8 + i * rowH + rowH / 2;
    const lab = el("text", { x: 4, y: y + 5, "font-size": 14, fill: "#1a1a1a" }, tlSvg);
    lab.textContent = ep.strategy;
    el("line", { x1: tx(0), x2: tx(ep.robot.length - 1), y1: y, y2: y, stroke: "#999", "stroke-width": 2 }, tlSvg);
    for (const r of ep.replans) {
      el("line", { x1: tx(r.step), x2: tx(r.step), y1: y - 8, y2: y + 8, stroke: r.ok ? COL.replan : COL.failed, "stroke-width": 1.6 }, tlSvg);
    }
    if (ep.collision_steps.length) {
      const k = ep.collision_steps[0];
      el("path", { d: "M" + tx(k) + "," + (y - 11) + " l-6,-8 h12 z", fill: COL.collision }, tlSvg);
    }
    const end = tx(ep.robot.length - 1);
    el("circle", { cx: end, cy: y, r: 5, fill: ep.outcome === "success" ? "#0a7d2c" : ep.outcome === "collision" ? COL.collision : "#a05a00" }, tlSvg);
    const o = el("text", { x: tlW - tlRight + 8, y: y + 5, "font-size": 14, fill: "#1a1a1a" }, tlSvg);
    o.textContent = ep.outcome + " @" + (ep.robot.length - 1);
  });
  for (let k = 0; k <= maxStep; k += niceStep(maxStep / 8)) {
    const t = el("text", { x: tx(k), y: rowH * eps.length + 20, "font-size": 12, "text-anchor": "middle", fill: "#555" }, tlSvg);
    t.textContent = k;
  }
  const cursor = el("line", { id: "cursor", x1: tx(0), x2: tx(0), y1: 0, y2: rowH * eps.length + 8, stroke: "#1a1a1a", "stroke-width": 2 }, tlSvg);
  function seekFromEvent(ev) {
    const r = tlSvg.getBoundingClientRect();
    const fx = ((ev.clientX - r.left) / r.width) * tlW;
    const k = Math.round(((fx - tlLeft) / (tlW - tlLeft - tlRight)) * maxStep);
    setStep(Math.max(0, Math.min(maxStep, k)));
  }
  tlSvg.addEventListener("mousedown", (ev) => { seekFromEvent(ev); const mv = (e) => seekFromEvent(e); window.addEventListener("mousemove", mv); window.addEventListener("mouseup", () => window.removeEventListener("mousemove", mv), { once: true }); });

  // Legend.
  const legend = h("div", { class: "legend" }, undefined, app);
  for (const [c, t] of [[COL.pillar, "pillar"], [COL.robot, "robot and its trail"], [COL.plan, "plan being followed"], [COL.oldPlan, "earlier plans"],
    [COL.obstacle, "moving obstacle and trail"], [COL.obstacleStatic, "static obstacle"], [COL.lidar, "lidar hits now"], [COL.replan, "replan (tick: timeline)"],
    [COL.failed, "failed replan"], [COL.goal, "goal"], [COL.collision, "collision"], [COL.keep, "branch values: keep / replan"]]) {
    const s = h("span", {}, undefined, legend);
    h("span", { class: "sw", style: "background:" + c }, undefined, s);
    s.appendChild(document.createTextNode(t));
  }

  function niceStep(x) {
    const p = Math.pow(10, Math.floor(Math.log10(Math.max(1, x))));
    for (const m of [1, 2, 5, 10]) if (m * p >= x) return m * p;
    return 10 * p;
  }

  function makePanel(ep, idx) {
    const div = h("div", { class: "panel" }, undefined, panelsDiv);
    const h2 = h("h2", {}, undefined, div);
    h2.appendChild(document.createTextNode(ep.strategy + ": "));
    h("span", { class: "outcome-" + ep.outcome }, ep.outcome, h2);
    h2.appendChild(document.createTextNode(" after " + ep.control_steps + " steps (" + fmt(ep.at_s, 1) + " s), NR " + ep.nr + ", SGT " + fmt(ep.sgt, 2)));
    const vb = [X0 - PAD_L, -(Y0 + H) - PAD_T, W + PAD_L + PAD_R, H + PAD_T + PAD_B];
    const svg = el("svg", { class: "map", id: "map-" + idx, viewBox: vb.join(" "), preserveAspectRatio: "xMidYMid meet" }, div);
    el("rect", { x: X0, y: -(Y0 + H), width: W, height: H, fill: "#ffffff", stroke: "#888", "stroke-width": S / 600 }, svg);
    // Axes in metres: ticks every 5 m (or a round number for other sizes).
    const tick = niceStep(S / 6);
    for (let x = Math.ceil(X0 / tick) * tick; x <= X0 + W + 1e-9; x += tick) {
      el("line", { x1: x, x2: x, y1: -Y0, y2: -Y0 + FS * 0.4, stroke: "#555", "stroke-width": S / 500 }, svg);
      const t = el("text", { x: x, y: -Y0 + FS * 1.35, "font-size": FS, "text-anchor": "middle", fill: "#333" }, svg);
      t.textContent = String(Math.round(x * 10) / 10);
    }
    for (let y = Math.ceil(Y0 / tick) * tick; y <= Y0 + H + 1e-9; y += tick) {
      el("line", { x1: X0 - FS * 0.4, x2: X0, y1: -y, y2: -y, stroke: "#555", "stroke-width": S / 500 }, svg);
      const t = el("text", { x: X0 - FS * 0.55, y: -y + FS * 0.35, "font-size": FS, "text-anchor": "end", fill: "#333" }, svg);
      t.textContent = String(Math.round(y * 10) / 10);
    }
    const xl = el("text", { x: X0 + W, y: -Y0 + FS * 2.1, "font-size": FS * 0.9, "text-anchor": "end", fill: "#333" }, svg);
    xl.textContent = "x [m]";
    const yl = el("text", { x: X0 - PAD_L + FS * 0.2, y: -(Y0 + H) - FS * 0.55, "font-size": FS * 0.9, fill: "#333" }, svg);
    yl.textContent = "y [m]";
    // Scale bar (5 m on the 25 m floor) in the lower-left corner of the floor.
    const bar = tick;
    const bx = X0, by = -Y0 + FS * 2.9;
    el("path", { d: "M" + bx + "," + (by - FS * 0.3) + " v" + FS * 0.3 + " h" + bar + " v" + -FS * 0.3, fill: "none", stroke: "#000", "stroke-width": S / 250 }, svg);
    const bt = el("text", { x: bx + bar + FS * 0.4, y: by + FS * 0.1, "font-size": FS * 0.85 }, svg);
    bt.textContent = "scale: " + bar + " m";
    // Obstacles may leave the floor; draw only the part on it.
    const clip = el("clipPath", { id: "floor-" + idx }, el("defs", {}, svg));
    el("rect", { x: X0, y: -(Y0 + H), width: W, height: H }, clip);
    for (const p of map.pillars) el("rect", { x: p[0], y: -p[3], width: p[2] - p[0], height: p[3] - p[1], fill: COL.pillar }, svg);

    const sw = (px) => ({ "stroke-width": px, "vector-effect": "non-scaling-stroke" });
    const gPlans = el("g", { class: "old-plans" }, svg);
    ep.paths.forEach((p) => el("polyline", Object.assign({ points: pts(p), fill: "none", stroke: COL.oldPlan, "stroke-dasharray": "4 3" }, sw(1.5)), gPlans));
    const gTrails = el("g", { class: "obstacle-trails", "clip-path": "url(#floor-" + idx + ")" }, svg);
    const nObs = ep.obstacles.length ? ep.obstacles[0].length / 2 : 0;
    const isStatic = [];
    for (let o = 0; o < nObs; o++) {
      let st = true;
      for (const s of ep.obstacles) if (s[2 * o] !== ep.obstacles[0][2 * o] || s[2 * o + 1] !== ep.obstacles[0][2 * o + 1]) { st = false; break; }
      isStatic.push(st);
    }
    const trails = [];
    for (let o = 0; o < nObs; o++) trails.push(el("polyline", Object.assign({ fill: "none", stroke: COL.trail, "stroke-opacity": 0.55 }, sw(1.5)), gTrails));
    const plan = el("polyline", Object.assign({ class: "plan", fill: "none", stroke: COL.plan }, sw(3.2)), svg);
    const robotTrail = el("polyline", Object.assign({ class: "robot-trail", fill: "none", stroke: COL.robotTrail }, sw(2.2)), svg);
    const gReplans = el("g", { class: "replans" }, svg);
    const marks = ep.replans.map((r) => {
      const m = S / 90;
      return el("path", Object.assign({ d: "M" + (r.x - m) + "," + (-r.y - m) + " l" + 2 * m + "," + 2 * m + " m0," + -2 * m + " l" + -2 * m + "," + 2 * m, stroke: r.ok ? COL.replan : COL.failed }, sw(2)), gReplans);
    });
    const gObs = el("g", { class: "obstacles", "clip-path": "url(#floor-" + idx + ")" }, svg);
    const discs = [];
    for (let o = 0; o < nObs; o++) {
      discs.push(el("circle", Object.assign({ r: ep.obstacle_radius_m, fill: isStatic[o] ? COL.obstacleStatic : COL.obstacle, "fill-opacity": isStatic[o] ? 0.85 : 0.45, stroke: isStatic[o] ? COL.obstacleStatic : COL.obstacle }, sw(1.5)), gObs));
    }
    const lidar = el("path", { class: "lidar", fill: COL.lidar }, svg);
    const g = map.resolution;
    const goalR = S / 70;
    el("path", Object.assign({ d: "M" + (ep.goal[0] - goalR) + "," + -ep.goal[1] + " h" + 2 * goalR + " M" + ep.goal[0] + "," + (-ep.goal[1] - goalR) + " v" + 2 * goalR, stroke: COL.goal }, sw(3)), svg);
    el("circle", Object.assign({ cx: ep.goal[0], cy: -ep.goal[1], r: goalR * 0.9, fill: "none", stroke: COL.goal }, sw(2.5)), svg);
    const robot = el("circle", Object.assign({ id: "robot-" + idx, class: "robot", r: Math.max(ep.robot_radius_m, S / 90), fill: COL.robot, stroke: "#ffffff" }, sw(1.5)), svg);
    const heading = el("line", Object.assign({ stroke: "#ffffff" }, sw(2)), svg);
    // The branch values of the current decision, beside the robot.
    const gBranch = el("g", { class: "branch" }, svg);
    const branchBg = el("rect", { rx: FS * 0.2, fill: "#ffffff", "fill-opacity": 0.9, stroke: COL.keep, "stroke-width": S / 700 }, gBranch);
    const branchTxt = el("text", { "font-size": FS * 0.85, fill: "#1a1a1a" }, gBranch);
    const status = h("div", { class: "status" }, "", div);
    return { ep, svg, plan, robotTrail, discs, trails, lidar, robot, heading, marks, gPlans, gBranch, branchBg, branchTxt, status, isStatic, g };
  }

  function pathIndexAt(ep, k) {
    let n = 0;
    for (const r of ep.replans) if (r.step <= k) n++;
    return Math.min(n, ep.paths.length - 1);
  }
  function decisionAt(ep, k) {
    let d = null;
    for (const x of ep.decisions) { if (x.step <= k) d = x; else break; }
    return d;
  }

  function draw(p, k) {
    const ep = p.ep;
    const last = ep.robot.length - 1;
    const kk = Math.min(k, last);
    const pose = ep.robot[kk];
    p.robot.setAttribute("cx", pose[0]);
    p.robot.setAttribute("cy", -pose[1]);
    p.robot.setAttribute("data-x", pose[0]);
    p.robot.setAttribute("data-y", pose[1]);
    p.robot.setAttribute("data-step", kk);
    const inCollision = ep.collision_steps.indexOf(kk) >= 0;
    p.robot.setAttribute("fill", inCollision ? COL.collision : COL.robot);
    const hr = Number(p.robot.getAttribute("r"));
    p.heading.setAttribute("x1", pose[0]); p.heading.setAttribute("y1", -pose[1]);
    p.heading.setAttribute("x2", pose[0] + hr * Math.cos(pose[2])); p.heading.setAttribute("y2", -pose[1] - hr * Math.sin(pose[2]));
    let trail = "";
    for (let i = 0; i <= kk; i++) trail += ep.robot[i][0] + "," + (-ep.robot[i][1]) + " ";
    p.robotTrail.setAttribute("points", trail);
    const obs = ep.obstacles[kk];
    for (let o = 0; o < p.discs.length; o++) {
      p.discs[o].setAttribute("cx", obs[2 * o]);
      p.discs[o].setAttribute("cy", -obs[2 * o + 1]);
      if (!p.isStatic[o]) {
        let s = "";
        for (let i = 0; i <= kk; i++) s += ep.obstacles[i][2 * o] + "," + (-ep.obstacles[i][2 * o + 1]) + " ";
        p.trails[o].setAttribute("points", s);
      }
    }
    const pi = pathIndexAt(ep, kk);
    p.plan.setAttribute("points", pts(ep.paths[pi]));
    ep.replans.forEach((r, i) => p.marks[i].setAttribute("visibility", r.step <= kk ? "visible" : "hidden"));
    Array.from(p.gPlans.children).forEach((c, i) => c.setAttribute("visibility", optPlans.checked && i < pi ? "visible" : "hidden"));
    if (optLidar.checked) {
      const hits = ep.lidar[kk] || [];
      const g = p.g, x0 = map.origin[0], y0 = map.origin[1];
      let d = "";
      for (let i = 0; i + 1 < hits.length; i += 2) {
        const x = x0 + hits[i] * g, y = y0 + (hits[i + 1] + 1) * g;
        d += "M" + x.toFixed(2) + "," + (-y).toFixed(2) + "h" + g + "v" + g + "h" + -g + "z";
      }
      p.lidar.setAttribute("d", d);
    } else p.lidar.setAttribute("d", "");
    const d = decisionAt(ep, kk);
    let text = "step " + kk + (kk < k ? " (episode over)" : "") + ": " + fmt(pose[0], 2) + ", " + fmt(pose[1], 2) + " m";
    if (inCollision) text += "; IN COLLISION";
    text += "; plan " + pi + " of " + (ep.paths.length - 1) + " replans";
    if (d) {
      const ch = d.action;
      const diff = d.values[0] !== null && d.values[1] !== null ? d.values[1] - d.values[0] : null;
      text += "; decision at step " + d.step + ": keep " + fmt(d.values[0], 2) + ", replan " + fmt(d.values[1], 2) + " → " + ch + (diff !== null ? " (replan − keep = " + fmt(diff, 2) + ")" : "");
      const at = ep.robot[Math.min(d.step, last)];
      p.branchTxt.textContent = "keep " + fmt(d.values[0], 2) + " | replan " + fmt(d.values[1], 2) + " → " + ch;
      const bx = at[0] + S / 40, by = -at[1] - S / 40;
      p.branchTxt.setAttribute("x", bx); p.branchTxt.setAttribute("y", by);
      p.branchBg.setAttribute("x", bx - FS * 0.2); p.branchBg.setAttribute("y", by - FS * 0.85);
      p.branchBg.setAttribute("width", FS * 0.47 * p.branchTxt.textContent.length + FS * 0.4); p.branchBg.setAttribute("height", FS * 1.15);
      p.branchBg.setAttribute("stroke", ch === "replan" ? COL.replanBranch : COL.keep);
      p.gBranch.setAttribute("visibility", "visible");
    } else p.gBranch.setAttribute("visibility", "hidden");
    p.status.textContent = text;
  }

  let step = 0, timer = null;
  function setStep(k) {
    step = Math.max(0, Math.min(maxStep, k));
    slider.value = String(step);
    stepLabel.textContent = "step " + step + " / " + maxStep + " (t = " + (step * DATA.control_dt_s).toFixed(1) + " s)";
    cursor.setAttribute("x1", tx(step)); cursor.setAttribute("x2", tx(step));
    for (const p of panels) draw(p, step);
  }
  function play(on) {
    if (timer) { clearInterval(timer); timer = null; }
    if (on) {
      if (step >= maxStep) setStep(0);
      timer = setInterval(() => { if (step >= maxStep) play(false); else setStep(step + 1); }, (DATA.control_dt_s * 1000) / Number(speed.value));
    }
    playBtn.textContent = timer ? "❚❚ Pause" : "▶ Play";
  }
  slider.addEventListener("input", () => setStep(Number(slider.value)));
  playBtn.addEventListener("click", () => play(!timer));
  speed.addEventListener("change", () => { if (timer) play(true); });
  optLidar.addEventListener("change", () => setStep(step));
  optPlans.addEventListener("change", () => setStep(step));
  window.addEventListener("keydown", (ev) => {
    if (ev.target && ev.target.tagName === "SELECT") return;
    const n = ev.shiftKey ? 10 : 1;
    if (ev.key === "ArrowRight") { setStep(step + n); ev.preventDefault(); }
    else if (ev.key === "ArrowLeft") { setStep(step - n); ev.preventDefault(); }
    else if (ev.key === " ") { play(!timer); ev.preventDefault(); }
    else if (ev.key === "Home") { setStep(0); ev.preventDefault(); }
    else if (ev.key === "End") { setStep(maxStep); ev.preventDefault(); }
  });
  window.replanView = { setStep, get step() { return step; }, maxStep };
  setStep(0);
})();
