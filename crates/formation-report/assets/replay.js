/* formation-report: the animated replay of a run, drawn on a canvas.
 * Reads the JSON in #run-data ({palette, speeds, runs: [...]}), interpolates
 * linearly between frames, plays with requestAnimationFrame at a speed relative
 * to simulated time, and stops at the end (play again restarts from t = 0).
 * Followers are those of run.robots (their numbers from 1): every follower of
 * a full run, the selected ones of an aggregate run.
 * Exposes window.formationReplay = { time(), robotPositions(), playing() }. */
(function () {
  "use strict";

  const data = JSON.parse(document.getElementById("run-data").textContent);
  const palette = data.palette;
  const runs = data.runs;
  const canvas = document.getElementById("replay-canvas");
  const ctx = canvas.getContext("2d");
  const playButton = document.getElementById("play");
  const speedSelect = document.getElementById("speed");
  const slider = document.getElementById("time-slider");
  const display = document.getElementById("time-display");
  const total = document.getElementById("time-total");
  const legend = document.getElementById("legend");
  const runSelect = document.getElementById("run-select");
  const followBox = document.getElementById("follow");

  const LINK_COLOR = "rgba(70, 70, 70, 0.75)";
  const GRID_COLOR = "#eceff2";
  const LABEL_COLOR = "#8a949e";
  const ROBOT_SIZE = 15; /* px, nose to tail */
  const MARGIN = 30; /* px around the run's extent */

  const state = {
    run: null,
    t: 0,
    playing: false,
    last: null,
    speed: 1,
    scheduled: false,
    view: null,
    follow: false,
  };

  function followerColor(i) {
    const f = palette.followers;
    return f[i % f.length];
  }

  /* The colour of the run's k-th follower, by its number. */
  function robotColor(run, k) {
    return followerColor(run.robots[k] - 1);
  }

  function wrapPi(a) {
    return a - 2 * Math.PI * Math.floor((a + Math.PI) / (2 * Math.PI));
  }

  /* Extent and time span of a run, once. */
  function prepare(run) {
    if (run.prepared) {
      return;
    }
    let minX = Infinity;
    let maxX = -Infinity;
    let minY = Infinity;
    let maxY = -Infinity;
    function add(values, stride) {
      for (let k = 0; k + 1 < values.length; k += stride) {
        const x = values[k];
        const y = values[k + 1];
        if (Number.isFinite(x) && Number.isFinite(y)) {
          minX = Math.min(minX, x);
          maxX = Math.max(maxX, x);
          minY = Math.min(minY, y);
          maxY = Math.max(maxY, y);
        }
      }
    }
    add(run.reference, 3);
    add(run.leader, 3);
    run.followerPoses.forEach(function (p) { add(p, 3); });
    run.formationPoints.forEach(function (p) { add(p, 2); });
    if (!Number.isFinite(minX)) {
      minX = -1; maxX = 1; minY = -1; maxY = 1;
    }
    const span = Math.max(maxX - minX, maxY - minY, 1e-6);
    const pad = Math.max(0.02 * span, 0.5);
    run.extent = { minX: minX - pad, maxX: maxX + pad, minY: minY - pad, maxY: maxY + pad };
    run.t0 = run.t.length ? run.t[0] : 0;
    run.t1 = run.t.length ? run.t[run.t.length - 1] : 0;
    run.trail = Math.max(5, Math.min(30, 0.25 * (run.t1 - run.t0)));
    /* The formation's size: how far a formation point gets from the leader. */
    let radius = 0;
    run.formationPoints.forEach(function (p) {
      for (let k = 0; 2 * k + 1 < p.length; k++) {
        const d = Math.hypot(p[2 * k] - run.leader[3 * k], p[2 * k + 1] - run.leader[3 * k + 1]);
        if (Number.isFinite(d)) {
          radius = Math.max(radius, d);
        }
      }
    });
    run.radius = radius;
    run.prepared = true;
  }

  /* [i, f]: time t lies at fraction f between frames i and i + 1. */
  function locate(run, t) {
    const ts = run.t;
    const n = ts.length;
    if (n < 2 || t <= ts[0]) {
      return [0, 0];
    }
    if (t >= ts[n - 1]) {
      return [n - 1, 0];
    }
    let lo = 0;
    let hi = n - 1;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (ts[mid] <= t) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    return [lo, (t - ts[lo]) / (ts[hi] - ts[lo])];
  }

  function poseAt(values, i, f) {
    const a = 3 * i;
    const x = values[a];
    const y = values[a + 1];
    const th = values[a + 2];
    if (f === 0 || a + 5 >= values.length) {
      return [x, y, th];
    }
    return [
      x + f * (values[a + 3] - x),
      y + f * (values[a + 4] - y),
      th + f * wrapPi(values[a + 5] - th),
    ];
  }

  function pointAt(values, i, f) {
    const a = 2 * i;
    const x = values[a];
    const y = values[a + 1];
    if (f === 0 || a + 3 >= values.length) {
      return [x, y];
    }
    return [x + f * (values[a + 2] - x), y + f * (values[a + 3] - y)];
  }

  /* Leader then followers: [[x, y], ...] at time t. */
  function positionsAt(run, t) {
    if (!run || !run.t.length) {
      return [];
    }
    const at = locate(run, t);
    const out = [poseAt(run.leader, at[0], at[1]).slice(0, 2)];
    run.followerPoses.forEach(function (p) {
      out.push(poseAt(p, at[0], at[1]).slice(0, 2));
    });
    return out;
  }

  function layout() {
    const run = state.run;
    const e = run.extent;
    const width = Math.max(canvas.clientWidth || canvas.parentElement.clientWidth || 800, 200);
    const dx = e.maxX - e.minX;
    const dy = e.maxY - e.minY;
    const tallest = Math.max(320, Math.min(0.85 * width, 0.72 * (window.innerHeight || 800)));
    const height = Math.round(Math.max(280, Math.min(tallest, width * dy / dx + 2 * MARGIN)));
    canvas.style.height = height + "px";
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(width * dpr);
    canvas.height = Math.round(height * dpr);
    const scale = Math.min((width - 2 * MARGIN) / dx, (height - 2 * MARGIN) / dy);
    /* Following the leader: a window of a few formation sizes around it. */
    const half = Math.max(3 * run.radius, 6);
    state.view = {
      width: width,
      height: height,
      dpr: dpr,
      scale: scale,
      cx: width / 2,
      cy: height / 2,
      wx: (e.minX + e.maxX) / 2,
      wy: (e.minY + e.maxY) / 2,
      fit: { scale: scale, wx: (e.minX + e.maxX) / 2, wy: (e.minY + e.maxY) / 2 },
      followScale: Math.max(scale, Math.min(width, height) / (2 * half)),
    };
  }

  /* The view's centre and scale: the whole run, or around the leader. */
  function aim(leader) {
    const v = state.view;
    if (state.follow && Number.isFinite(leader[0]) && Number.isFinite(leader[1])) {
      v.scale = v.followScale;
      v.wx = leader[0];
      v.wy = leader[1];
    } else {
      v.scale = v.fit.scale;
      v.wx = v.fit.wx;
      v.wy = v.fit.wy;
    }
  }

  function sx(x) {
    const v = state.view;
    return v.cx + (x - v.wx) * v.scale;
  }

  function sy(y) {
    const v = state.view;
    return v.cy - (y - v.wy) * v.scale;
  }

  function niceStep(raw) {
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const m = raw / p;
    return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * p;
  }

  function drawGrid() {
    const v = state.view;
    const step = niceStep(90 / v.scale);
    const x0 = v.wx - v.cx / v.scale;
    const x1 = v.wx + v.cx / v.scale;
    const y0 = v.wy - v.cy / v.scale;
    const y1 = v.wy + v.cy / v.scale;
    const digits = step < 1 ? Math.ceil(-Math.log10(step)) : 0;
    ctx.save();
    ctx.lineWidth = 1;
    ctx.strokeStyle = GRID_COLOR;
    ctx.fillStyle = LABEL_COLOR;
    ctx.font = "11px system-ui, sans-serif";
    ctx.beginPath();
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      const px = Math.round(sx(x)) + 0.5;
      ctx.moveTo(px, 0);
      ctx.lineTo(px, v.height);
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      const py = Math.round(sy(y)) + 0.5;
      ctx.moveTo(0, py);
      ctx.lineTo(v.width, py);
    }
    ctx.stroke();
    ctx.textBaseline = "bottom";
    ctx.textAlign = "center";
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      const px = sx(x);
      if (px > 30 && px < v.width - 30) {
        ctx.fillText((Math.abs(x) < step / 2 ? 0 : x).toFixed(digits), px, v.height - 3);
      }
    }
    ctx.textAlign = "left";
    ctx.textBaseline = "middle";
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      const py = sy(y);
      if (py > 14 && py < v.height - 20) {
        ctx.fillText((Math.abs(y) < step / 2 ? 0 : y).toFixed(digits), 4, py);
      }
    }
    ctx.textAlign = "right";
    ctx.textBaseline = "top";
    ctx.fillText("grid " + step.toFixed(digits) + " m", v.width - 6, 5);
    ctx.restore();
  }

  /* The whole path, faint, then the last run.trail seconds, fading. */
  function drawPath(values, stride, color, at, t, width) {
    const run = state.run;
    const n = Math.floor(values.length / stride);
    if (n < 2) {
      return;
    }
    ctx.save();
    ctx.strokeStyle = color;
    ctx.lineCap = "round";
    ctx.lineJoin = "round";
    ctx.globalAlpha = 0.2;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let k = 0; k < n; k++) {
      const x = sx(values[stride * k]);
      const y = sy(values[stride * k + 1]);
      if (k === 0) {
        ctx.moveTo(x, y);
      } else {
        ctx.lineTo(x, y);
      }
    }
    ctx.stroke();
    ctx.lineWidth = width;
    const now = stride === 3 ? poseAt(values, at[0], at[1]) : pointAt(values, at[0], at[1]);
    let px = sx(now[0]);
    let py = sy(now[1]);
    for (let k = at[0]; k >= 0; k--) {
      const age = t - run.t[k];
      if (age > run.trail) {
        break;
      }
      const x = sx(values[stride * k]);
      const y = sy(values[stride * k + 1]);
      ctx.globalAlpha = 0.85 * (1 - age / run.trail);
      ctx.beginPath();
      ctx.moveTo(px, py);
      ctx.lineTo(x, y);
      ctx.stroke();
      px = x;
      py = y;
    }
    ctx.restore();
  }

  function drawRobot(pose, color, label, alpha) {
    const x = sx(pose[0]);
    const y = sy(pose[1]);
    const c = Math.cos(pose[2]);
    const s = -Math.sin(pose[2]); /* screen y points down */
    const len = ROBOT_SIZE;
    const half = 0.32 * ROBOT_SIZE;
    ctx.save();
    ctx.globalAlpha = alpha;
    ctx.beginPath();
    ctx.moveTo(x + 0.62 * len * c, y + 0.62 * len * s);
    ctx.lineTo(x - 0.38 * len * c - half * s, y - 0.38 * len * s + half * c);
    ctx.lineTo(x - 0.38 * len * c + half * s, y - 0.38 * len * s - half * c);
    ctx.closePath();
    ctx.fillStyle = color;
    ctx.fill();
    ctx.lineWidth = 1.2;
    ctx.strokeStyle = "#ffffff";
    ctx.stroke();
    ctx.globalAlpha = 1;
    if (label) {
      ctx.font = "600 11px system-ui, sans-serif";
      ctx.fillStyle = color;
      ctx.textAlign = "left";
      ctx.textBaseline = "bottom";
      ctx.fillText(label, x + 9, y - 7);
    }
    ctx.restore();
  }

  function drawMarker(point, color) {
    ctx.save();
    ctx.beginPath();
    ctx.arc(sx(point[0]), sy(point[1]), 4.5, 0, 2 * Math.PI);
    ctx.lineWidth = 1.6;
    ctx.strokeStyle = color;
    ctx.stroke();
    ctx.restore();
  }

  function drawLinks(leader, followers) {
    const run = state.run;
    ctx.save();
    ctx.strokeStyle = LINK_COLOR;
    ctx.lineWidth = 1;
    ctx.setLineDash([5, 4]);
    ctx.beginPath();
    run.links.forEach(function (link) {
      const a = followers[link[0]];
      const b = followers[link[1]];
      if (a && b) {
        ctx.moveTo(sx(a[0]), sy(a[1]));
        ctx.lineTo(sx(b[0]), sy(b[1]));
      }
    });
    run.hearsLeader.forEach(function (i) {
      const b = followers[i];
      if (b) {
        ctx.moveTo(sx(leader[0]), sy(leader[1]));
        ctx.lineTo(sx(b[0]), sy(b[1]));
      }
    });
    ctx.stroke();
    ctx.restore();
  }

  function draw() {
    const run = state.run;
    const v = state.view;
    ctx.setTransform(v.dpr, 0, 0, v.dpr, 0, 0);
    ctx.fillStyle = "#ffffff";
    ctx.fillRect(0, 0, v.width, v.height);
    if (!run.t.length) {
      ctx.fillStyle = LABEL_COLOR;
      ctx.fillText("no frames", 10, 20);
      return;
    }
    const t = state.t;
    const at = locate(run, t);
    aim(poseAt(run.leader, at[0], at[1]));
    drawGrid();
    drawPath(run.reference, 3, palette.reference, at, t, 1.5);
    drawPath(run.leader, 3, palette.leader, at, t, 2);
    run.followerPoses.forEach(function (p, i) {
      drawPath(p, 3, robotColor(run, i), at, t, 2);
    });
    const reference = poseAt(run.reference, at[0], at[1]);
    const leader = poseAt(run.leader, at[0], at[1]);
    const followers = run.followerPoses.map(function (p) {
      return poseAt(p, at[0], at[1]);
    });
    drawLinks(leader, followers);
    run.formationPoints.forEach(function (p, i) {
      drawMarker(pointAt(p, at[0], at[1]), robotColor(run, i));
    });
    drawRobot(reference, palette.reference, "", 0.8);
    followers.forEach(function (p, i) {
      drawRobot(p, robotColor(run, i), String(run.robots[i]), 1);
    });
    drawRobot(leader, palette.leader, "L", 1);
  }

  function showTime() {
    display.textContent = "t = " + state.t.toFixed(2) + " s";
    if (document.activeElement !== slider || state.playing) {
      slider.value = String(state.t);
    }
  }

  function tick(now) {
    state.scheduled = false;
    const run = state.run;
    if (state.playing) {
      if (state.last !== null) {
        const elapsed = Math.min(Math.max((now - state.last) / 1000, 0), 0.5);
        state.t += elapsed * state.speed;
      }
      state.last = now;
      if (state.t >= run.t1) {
        state.t = run.t1;
        setPlaying(false);
      }
    }
    draw();
    showTime();
    if (state.playing) {
      schedule();
    }
  }

  function schedule() {
    if (!state.scheduled) {
      state.scheduled = true;
      window.requestAnimationFrame(tick);
    }
  }

  function setPlaying(playing) {
    const run = state.run;
    if (playing && state.t >= run.t1) {
      state.t = run.t0;
    }
    state.playing = playing && run.t.length > 1;
    state.last = null;
    playButton.textContent = state.playing ? "❚❚ Pause" : "▶ Play";
    playButton.setAttribute("aria-pressed", state.playing ? "true" : "false");
    schedule();
  }

  function item(swatch, text) {
    const span = document.createElement("span");
    span.className = "item";
    span.appendChild(swatch);
    span.appendChild(document.createTextNode(text));
    legend.appendChild(span);
  }

  function swatch(kind, color) {
    const el = document.createElement("span");
    el.className = kind;
    if (kind === "tri") {
      el.style.background = color;
    } else if (kind === "ring") {
      el.style.borderColor = color;
    }
    return el;
  }

  function buildLegend() {
    const run = state.run;
    legend.textContent = "";
    item(swatch("tri", palette.reference), "reference");
    item(swatch("tri", palette.leader), "leader (L)");
    run.robots.forEach(function (id, i) {
      item(swatch("tri", robotColor(run, i)), "follower " + id);
    });
    if (run.robots.length > 0) {
      item(swatch("ring", "#777"), "formation point");
    }
    if (run.links.length || run.hearsLeader.length) {
      item(swatch("dash"), "communication link");
    }
    item(swatch("trail"), "last " + run.trail.toFixed(0) + " s");
  }

  function selectRun(index) {
    state.run = runs[index];
    prepare(state.run);
    state.t = state.run.t0;
    slider.min = String(state.run.t0);
    slider.max = String(state.run.t1);
    slider.step = "any";
    if (total) {
      total.textContent = "/ " + state.run.t1.toFixed(2) + " s";
    }
    buildLegend();
    layout();
    state.last = null;
    draw();
    showTime();
  }

  /* Default speed: the whole run in at most 40 s of real time. */
  function defaultSpeed(run) {
    const speeds = data.speeds || [1];
    const span = run.t1 - run.t0;
    for (let k = 0; k < speeds.length; k++) {
      if (speeds[k] >= 1 && span / speeds[k] <= 40) {
        return speeds[k];
      }
    }
    return speeds[speeds.length - 1];
  }

  if (!runs.length) {
    return;
  }
  selectRun(0);
  state.speed = defaultSpeed(state.run);
  speedSelect.value = String(state.speed);

  playButton.addEventListener("click", function () {
    setPlaying(!state.playing);
  });
  speedSelect.addEventListener("change", function () {
    const s = parseFloat(speedSelect.value);
    state.speed = Number.isFinite(s) && s > 0 ? s : 1;
  });
  slider.addEventListener("input", function () {
    const t = parseFloat(slider.value);
    if (Number.isFinite(t)) {
      state.t = Math.min(Math.max(t, state.run.t0), state.run.t1);
      state.last = null;
      display.textContent = "t = " + state.t.toFixed(2) + " s";
      schedule();
    }
  });
  if (runSelect) {
    runSelect.addEventListener("change", function () {
      const playing = state.playing;
      selectRun(parseInt(runSelect.value, 10) || 0);
      setPlaying(playing);
    });
  }
  if (followBox) {
    followBox.checked = false;
    followBox.addEventListener("change", function () {
      state.follow = followBox.checked;
      schedule();
    });
  }
  window.addEventListener("resize", function () {
    layout();
    draw();
  });
  document.addEventListener("keydown", function (event) {
    const tag = event.target && event.target.tagName;
    if (event.key === " " && tag !== "INPUT" && tag !== "SELECT" && tag !== "BUTTON" && tag !== "TEXTAREA") {
      event.preventDefault();
      setPlaying(!state.playing);
    }
  });

  window.formationReplay = {
    time: function () { return state.t; },
    robotPositions: function () { return positionsAt(state.run, state.t); },
    playing: function () { return state.playing; },
    play: function () { setPlaying(true); },
    pause: function () { setPlaying(false); },
    seek: function (t) {
      state.t = Math.min(Math.max(Number(t) || 0, state.run.t0), state.run.t1);
      schedule();
    },
  };
})();
