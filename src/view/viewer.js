// mdlc view: replays the run record embedded in this page (the JSON in #mdlc-record, format in
// docs/viewer.md). The robot is posed by forward kinematics of the model the record carries,
// exactly as `Record::bodies_at` does on the Rust side, and drawn with Canvas 2D: flat-shaded
// polygons sorted far to near (painter's algorithm), which needs no GPU. The only global is
// window.mdlcView, the API the browser test drives.
"use strict";

(function () {
  const DEG = Math.PI / 180;
  const KINDS = {
    fall: { color: "#d6453a", says: "the robot fell" },
    behavior: { color: "#2f6fed", says: "a behavior started" },
    phase: { color: "#8b95a7", says: "a phase started" },
  };
  const ACCENT = "#2f6fed";
  const INK = "#1b2230";
  const MUTED = "#687386";
  const THUMB = 14; // px, the scrubber thumb's width (--thumb in viewer.css)

  // The scene: field line width (m), camera near plane (m) and vertical field of view, the light.
  const LINE = 0.05;
  const NEAR = 0.02;
  const FOV = 45 * DEG;
  const LIGHT = normalize([-0.45, 0.35, 0.82]);
  const COLORS = {
    torso: [63, 104, 214],
    chest: [246, 196, 72],
    shell: [232, 231, 226],
    joint: [74, 81, 96],
    goal: [250, 250, 250],
    ball: [250, 250, 246],
  };

  // ---------------------------------------------------------------------------------------
  // Vectors [x, y, z], quaternions [w, x, y, z] and rigid poses {p, q}.

  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function scale(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function normalize(a) {
    const n = Math.hypot(a[0], a[1], a[2]);
    return n > 0 ? scale(a, 1 / n) : [0, 0, 0];
  }

  function qmul(a, b) {
    return [
      a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
      a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
      a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
      a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ];
  }
  // v turned by the unit quaternion q.
  function qrot(q, v) {
    const u = [q[1], q[2], q[3]];
    const t = scale(cross(u, v), 2);
    return add(add(v, scale(t, q[0])), cross(u, t));
  }
  function qaxis(axis, angle) {
    const s = Math.sin(angle / 2);
    return [Math.cos(angle / 2), axis[0] * s, axis[1] * s, axis[2] * s];
  }
  function compose(a, b) { return { p: add(a.p, qrot(a.q, b.p)), q: qmul(a.q, b.q) }; }
  function apply(pose, v) { return add(pose.p, qrot(pose.q, v)); }

  // ---------------------------------------------------------------------------------------
  // Reading the record. The Rust side checks what it writes, but the page is opened on its own
  // and must survive anything: what is malformed is ignored (non-finite numbers, short rows);
  // only what leaves nothing to show is refused, by a RecordError whose message the page shows.

  class RecordError extends Error {}

  function finite(v) { return typeof v === "number" && Number.isFinite(v); }
  function list(v) { return Array.isArray(v) ? v : []; }
  function text(v, fallback) { return typeof v === "string" && v !== "" ? v : fallback; }
  function index(v, below) { return Number.isInteger(v) && v >= 0 && v < below ? v : null; }
  function numbers(v, n) {
    return Array.isArray(v) && v.length >= n && v.slice(0, n).every(finite) ? v.slice(0, n) : null;
  }
  // A unit quaternion from [w, x, y, z] that is one to within rounding, normalised as the Rust
  // side does; looser than its 1e-3, so that a record rounded to 3 decimals still shows.
  function unitQuat(v) {
    const q = numbers(v, 4);
    const n = q && Math.hypot(q[0], q[1], q[2], q[3]);
    return q && Math.abs(n - 1) < 0.05 ? q.map((c) => c / n) : null;
  }

  function readRecord() {
    const element = document.getElementById("mdlc-record");
    let raw;
    try {
      raw = JSON.parse(element ? element.textContent : "");
    } catch (e) {
      throw new RecordError("The record in this page is not JSON (" + e.message + ").");
    }
    if (!raw || typeof raw !== "object" || raw.format !== "mdlc-record") {
      throw new RecordError("This page does not hold an mdlc record: its format is not \u201cmdlc-record\u201d.");
    }
    if (raw.version !== 1) {
      throw new RecordError("The record is of version " + String(raw.version) + "; this viewer reads version 1.");
    }
    const frames = raw.frames && typeof raw.frames === "object" ? raw.frames : {};
    const t = readTimes(list(frames.t));
    const n = t.length;
    const model = readModel(raw.model);
    const joints = list(raw.joints).map((j, k) => readJoint(j, k, model));
    const row = (r) => joints.map((_, k) => (Array.isArray(r) && finite(r[k]) ? r[k] : null));
    const perFrame = (v, read) => {
      const values = list(v);
      return Array.from({ length: n }, (_, k) => read(values[k]));
    };
    const torso = perFrame(frames.torso, (p) => {
      const at = numbers(p, 3);
      const q = unitQuat(list(p).slice(3));
      return at && q ? { p: at, q } : null;
    });
    return {
      title: text(raw.title, document.title || "mdlc record"),
      producer: text(raw.producer, "?"),
      server: text(raw.server, "?"),
      robot: text(raw.robot, "the robot"),
      field: readField(raw.field),
      model, joints, n, t,
      torsoKnown: torso.map((p) => p !== null),
      torso: held(torso, true),
      angles: perFrame(frames.angles, row),
      targets: Array.isArray(frames.targets) ? perFrame(frames.targets, row) : null,
      ball: Array.isArray(frames.ball) ? held(perFrame(frames.ball, (b) => numbers(b, 3)), false) : null,
      events: readEvents(raw.events),
    };
  }

  // Frame times, kept in order (seeking searches them): one that is not a number or goes back
  // is the one before it.
  function readTimes(raw) {
    let last = raw.find(finite);
    if (last === undefined) last = 0;
    return raw.map((v) => (last = finite(v) && v > last ? v : last));
  }

  // Each unknown entry gets the last known one; before the first, the first when `back`.
  function held(values, back) {
    const first = values.find((v) => v !== null) || null;
    let last = back ? first : null;
    return values.map((v) => (last = v !== null ? v : last));
  }

  function readJoint(j, k, model) {
    const o = j && typeof j === "object" ? j : {};
    return {
      name: text(o.name, "joint " + (k + 1)),
      model: model ? index(o.model, model.joints.length) : null,
      min: finite(o.min) ? o.min : null,
      max: finite(o.max) ? o.max : null,
    };
  }

  function readField(raw) {
    const f = raw && typeof raw === "object" ? raw : {};
    const defaults = {
      length: 30, width: 20, goal_width: 2.1, goal_depth: 0.6, goal_height: 0.8,
      penalty_length: 1.8, penalty_width: 6, center_radius: 2, ball_radius: 0.042,
    };
    const out = {};
    for (const key of Object.keys(defaults)) out[key] = finite(f[key]) && f[key] > 0 ? f[key] : defaults[key];
    return out;
  }

  function readEvents(raw) {
    return list(raw)
      .filter((e) => e && finite(e.t))
      .map((e) => ({ t: e.t, kind: Object.keys(KINDS).includes(e.kind) ? e.kind : "phase", label: text(e.label, "") }))
      .sort((a, b) => a.t - b.t);
  }

  // The kinematic model, or null without one. A model whose bodies or joints do not fit
  // together cannot be posed, so it is refused; a geom that cannot be drawn is left out.
  function readModel(raw) {
    if (!raw || typeof raw !== "object") return null;
    const bad = (what) => new RecordError("The record's model is not usable: " + what + ".");
    const joints = list(raw.joints).map((j, k) => {
      const axis = numbers(j && j.axis, 3);
      const pos = numbers(j && j.pos, 3);
      if (!axis || !pos || Math.hypot(axis[0], axis[1], axis[2]) < 1e-9) throw bad("joint " + k + " has no axis or anchor");
      return { axis: normalize(axis), pos, ref: finite(j.ref) ? j.ref : 0 };
    });
    const bodies = list(raw.bodies).map((raw, i) => {
      const b = raw && typeof raw === "object" ? raw : {};
      const parent = b.parent;
      if (i === 0 ? parent !== null && parent !== undefined : index(parent, i) === null) {
        throw bad("body " + i + " does not come after its parent");
      }
      const pos = numbers(b.pos, 3);
      const q = unitQuat(b.quat);
      if (!pos || !q) throw bad("body " + i + " has no pose");
      const hinges = list(b.joints).map((m) => index(m, joints.length));
      if (hinges.includes(null)) throw bad("body " + i + " names a joint the model does not have");
      return { name: text(b.name, "body " + i), parent: i === 0 ? null : parent, offset: { p: pos, q }, joints: hinges };
    });
    const rootTurn = unitQuat(raw.root_turn);
    if (bodies.length === 0 || !rootTurn) throw bad("it has no bodies or no root turn");
    const geoms = [];
    for (const g of list(raw.geoms)) {
      const body = index(g && g.body, bodies.length);
      const size = numbers(g && g.size, 3);
      const pos = numbers(g && g.pos, 3);
      const q = unitQuat(g && g.quat);
      if (body !== null && size && pos && q && size.every((s) => s >= 0)) {
        geoms.push({ body, shape: g.shape, size, offset: { p: pos, q } });
      }
    }
    return { bodies, joints, geoms, rootTurn };
  }

  // ---------------------------------------------------------------------------------------
  // Forward kinematics, as `Record::bodies_at`: the root's world pose is the torso's times
  // root_turn; each other body is its parent's pose times its offset times its hinges in order.

  function makeKinematics(model, joints) {
    const hinge = (j, deg) => {
      const r = qaxis(j.axis, (deg - j.ref) * DEG);
      return { p: sub(j.pos, qrot(r, j.pos)), q: r };
    };
    return function pose(torso, angles) {
      // A later record joint on the same model joint wins, as on the Rust side.
      const deg = model.joints.map(() => 0);
      joints.forEach((j, k) => {
        if (j.model !== null && angles && angles[k] !== null) deg[j.model] = angles[k];
      });
      const poses = [];
      for (const b of model.bodies) {
        let p = b.parent === null ? { p: torso.p, q: qmul(torso.q, model.rootTurn) } : compose(poses[b.parent], b.offset);
        if (b.parent !== null) for (const m of b.joints) p = compose(p, hinge(model.joints[m], deg[m]));
        poses.push(p);
      }
      return poses;
    };
  }

  // ---------------------------------------------------------------------------------------
  // Shapes. A solid is a convex mesh (vertices about its own origin, faces as vertex index
  // lists) or a ball of `radius` (drawn as a shaded disc, which is what a sphere looks like).

  function boxMesh(hx, hy, hz) {
    const verts = [];
    for (let i = 0; i < 8; i++) verts.push([i & 1 ? hx : -hx, i & 2 ? hy : -hy, i & 4 ? hz : -hz]);
    const faces = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]];
    return { verts, faces };
  }

  // A cylinder of radius r from z = -h to h; `caps` closes its ends (a capsule's are balls).
  function prismMesh(r, h, segments, caps) {
    const verts = [];
    const faces = [];
    for (let i = 0; i < segments; i++) {
      const a = (2 * Math.PI * i) / segments;
      verts.push([r * Math.cos(a), r * Math.sin(a), -h], [r * Math.cos(a), r * Math.sin(a), h]);
      const j = (i + 1) % segments;
      faces.push([2 * i, 2 * j, 2 * j + 1, 2 * i + 1]);
    }
    if (caps) {
      faces.push(verts.map((_, k) => k).filter((k) => k % 2 === 0));
      faces.push(verts.map((_, k) => k).filter((k) => k % 2 === 1));
    }
    return { verts, faces };
  }

  function ellipsoidMesh(a, b, c) {
    const rings = 6;
    const segments = 12;
    const verts = [[0, 0, -c], [0, 0, c]];
    const at = (ring, s) => 2 + (ring - 1) * segments + (s % segments);
    for (let ring = 1; ring < rings; ring++) {
      const phi = (Math.PI * ring) / rings - Math.PI / 2;
      for (let s = 0; s < segments; s++) {
        const theta = (2 * Math.PI * s) / segments;
        verts.push([a * Math.cos(phi) * Math.cos(theta), b * Math.cos(phi) * Math.sin(theta), c * Math.sin(phi)]);
      }
    }
    const faces = [];
    for (let s = 0; s < segments; s++) {
      faces.push([0, at(1, s + 1), at(1, s)], [1, at(rings - 1, s), at(rings - 1, s + 1)]);
      for (let ring = 1; ring < rings - 1; ring++) faces.push([at(ring, s), at(ring, s + 1), at(ring + 1, s + 1), at(ring + 1, s)]);
    }
    return { verts, faces };
  }

  // The solids of one geom, placed by `offset` in its body's frame.
  function geomSolids(g, color) {
    const [a, b, c] = g.size;
    const mesh = (m) => ({ mesh: m, offset: g.offset, color });
    const ball = (z, r) => ({ radius: r, offset: compose(g.offset, { p: [0, 0, z], q: [1, 0, 0, 0] }), color });
    switch (g.shape) {
      case "box": return [mesh(boxMesh(a, b, c))];
      case "sphere": return [ball(0, a)];
      case "capsule": return [mesh(prismMesh(a, b, 12, false)), ball(-b, a), ball(b, a)];
      case "cylinder": return [mesh(prismMesh(a, b, 16, true))];
      case "ellipsoid": return [mesh(ellipsoidMesh(a, b, c))];
      default: return [];
    }
  }

  // The robot's solids by body; the root's in the accent colour, small joint spheres dark.
  function robotSolids(model) {
    return model.geoms.map((g) => {
      const small = g.shape === "sphere" && g.size[0] < 0.02;
      const color = g.body === 0 ? COLORS.torso : small ? COLORS.joint : COLORS.shell;
      const solids = geomSolids(g, color);
      if (g.body === 0 && g.shape === "box") solids.push(chestPlate(g));
      return { body: g.body, solids };
    });
  }

  // A plate on the front of a torso box (the model's +x), so that a robot lying on its face and
  // one lying on its back look different.
  function chestPlate(g) {
    const [hx, hy, hz] = g.size;
    const t = 0.003;
    // The box's own axes are the model's unless it is turned; its +x face, found in its frame.
    const forward = qrot([g.offset.q[0], -g.offset.q[1], -g.offset.q[2], -g.offset.q[3]], [1, 0, 0]);
    const axis = [0, 1, 2].reduce((best, k) => (Math.abs(forward[k]) > Math.abs(forward[best]) ? k : best), 0);
    const half = [hx, hy, hz];
    const plate = half.map((h, k) => (k === axis ? t : 0.6 * h));
    const at = [0, 0, 0];
    at[axis] = Math.sign(forward[axis]) * (half[axis] + t);
    return { mesh: boxMesh(plate[0], plate[1], plate[2]), offset: compose(g.offset, { p: at, q: [1, 0, 0, 0] }), color: COLORS.chest };
  }

  // The robot's standing height at zero angles: what the default camera distance scales with.
  function standingHeight(parts, pose) {
    const poses = pose({ p: [0, 0, 0], q: [1, 0, 0, 0] }, null);
    let lo = Infinity;
    let hi = -Infinity;
    for (const part of parts) {
      for (const s of part.solids) {
        const at = compose(poses[part.body], s.offset);
        const points = s.mesh ? s.mesh.verts.map((v) => apply(at, v)) : [add(at.p, [0, 0, -s.radius]), add(at.p, [0, 0, s.radius])];
        for (const p of points) {
          lo = Math.min(lo, p[2]);
          hi = Math.max(hi, p[2]);
        }
      }
    }
    return hi > lo ? hi - lo : 0.5;
  }

  // ---------------------------------------------------------------------------------------
  // Camera: orbits `target` at `dist`, turned by `yaw` about z and raised by `pitch`.

  function makeCamera(orbit, width, height) {
    const c = Math.cos(orbit.pitch);
    const eye = add(orbit.target, scale([c * Math.cos(orbit.yaw), c * Math.sin(orbit.yaw), Math.sin(orbit.pitch)], orbit.dist));
    const fwd = normalize(sub(orbit.target, eye));
    const right = normalize(cross(fwd, [0, 0, 1]));
    const up = cross(right, fwd);
    return {
      eye, right, up, width, height,
      f: height / 2 / Math.tan(FOV / 2),
      // World point → camera space: x right, y up, z the distance ahead.
      view(p) {
        const d = sub(p, eye);
        return [dot(d, right), dot(d, up), dot(d, fwd)];
      },
      // Camera space (z >= NEAR) → CSS pixels on the canvas.
      project(c3) {
        return [width / 2 + (this.f * c3[0]) / c3[2], height / 2 - (this.f * c3[1]) / c3[2]];
      },
    };
  }

  // The part of a polygon (camera space) in front of the near plane (Sutherland–Hodgman).
  function clipNear(points) {
    const out = [];
    for (let i = 0; i < points.length; i++) {
      const a = points[i];
      const b = points[(i + 1) % points.length];
      if (a[2] >= NEAR) out.push(a);
      if (a[2] >= NEAR !== b[2] >= NEAR) {
        const s = (NEAR - a[2]) / (b[2] - a[2]);
        out.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), NEAR]);
      }
    }
    return out;
  }

  // A world polygon on the screen: clipped, then projected.
  function onScreen(cam, world) {
    return clipNear(world.map((p) => cam.view(p))).map((p) => cam.project(p));
  }
  // Adds a closed polygon (screen points) to the current path.
  function trace(ctx, pts) {
    pts.forEach((p, i) => (i === 0 ? ctx.moveTo(p[0], p[1]) : ctx.lineTo(p[0], p[1])));
    if (pts.length) ctx.closePath();
  }

  function rgb(c, s) {
    return "rgb(" + Math.min(255, c[0] * s) + "," + Math.min(255, c[1] * s) + "," + Math.min(255, c[2] * s) + ")";
  }

  // ---------------------------------------------------------------------------------------
  // The field: flat shapes drawn in order (nothing on the ground hides anything), each filled
  // on its own, even-odd (a line around a rectangle is its outer and inner outline), then goals.

  function rect(x0, y0, x1, y1) { return [[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]]; }
  function circle(x, y, r, segments) {
    return Array.from({ length: segments }, (_, i) => {
      const a = (2 * Math.PI * i) / segments;
      return [x + r * Math.cos(a), y + r * Math.sin(a), 0];
    });
  }
  // A line of width LINE around a rectangle.
  function frame(x0, y0, x1, y1) {
    const h = LINE / 2;
    return [rect(x0 - h, y0 - h, x1 + h, y1 + h), rect(x0 + h, y0 + h, x1 - h, y1 - h)];
  }

  function groundLayers(f) {
    const L = f.length / 2;
    const W = f.width / 2;
    const margin = Math.max(1, f.length * 0.05);
    const stripes = [];
    const count = 12;
    for (let i = 0; i < count; i += 2) {
      const x = -L + (f.length * i) / count;
      stripes.push(rect(x, -W, x + f.length / count, W));
    }
    const lines = [
      frame(-L, -W, L, W),
      [rect(-LINE / 2, -W, LINE / 2, W)],
      [circle(0, 0, f.center_radius + LINE / 2, 72), circle(0, 0, f.center_radius - LINE / 2, 72)],
      [circle(0, 0, 0.1, 16)],
    ];
    for (const side of [-1, 1]) {
      const x0 = side * (L - f.penalty_length);
      lines.push(frame(Math.min(x0, side * L), -f.penalty_width / 2, Math.max(x0, side * L), f.penalty_width / 2));
    }
    return [
      { loops: [rect(-200, -200, 200, 200)], fill: "#dfe5dc" },
      { loops: [rect(-L - margin, -W - margin, L + margin, W + margin)], fill: "#5b9a56" },
      { loops: [rect(-L, -W, L, W)], fill: "#68aa61" },
      { loops: stripes, fill: "#71b26a" },
      ...lines.map((loops) => ({ loops, fill: "rgba(255,255,255,0.92)" })),
    ];
  }

  // Posts and crossbar as boxes in world coordinates; the nets as translucent planes.
  function goalSolids(f) {
    const post = 0.05;
    const solids = [];
    const nets = [];
    for (const side of [-1, 1]) {
      const x = side * (f.length / 2 + post);
      const box = (p, h) => ({ mesh: boxMesh(h[0], h[1], h[2]), offset: { p, q: [1, 0, 0, 0] }, color: COLORS.goal });
      for (const y of [-1, 1]) solids.push(box([x, y * (f.goal_width / 2 + post), f.goal_height / 2], [post, post, f.goal_height / 2]));
      solids.push(box([x, 0, f.goal_height - post], [post, f.goal_width / 2 + 2 * post, post]));
      const x0 = side * (f.length / 2);
      const x1 = side * (f.length / 2 + f.goal_depth);
      const [y0, y1, h] = [-f.goal_width / 2, f.goal_width / 2, f.goal_height];
      nets.push(
        [[x1, y0, 0], [x1, y1, 0], [x1, y1, h], [x1, y0, h]],
        [[x0, y0, 0], [x1, y0, 0], [x1, y0, h], [x0, y0, h]],
        [[x0, y1, 0], [x1, y1, 0], [x1, y1, h], [x0, y1, h]],
        [[x0, y0, h], [x1, y0, h], [x1, y1, h], [x0, y1, h]],
      );
    }
    return { solids, nets };
  }

  // ---------------------------------------------------------------------------------------
  // Drawing the scene.

  function drawGround(ctx, cam, shapes) {
    for (const shape of shapes) {
      ctx.beginPath();
      for (const loop of shape.loops) trace(ctx, onScreen(cam, loop));
      ctx.fillStyle = shape.fill;
      ctx.fill("evenodd");
    }
  }

  // A polyline on the ground, broken where it passes behind the near plane.
  function strokePath(ctx, cam, points, style, width) {
    ctx.beginPath();
    let prev = null;
    let pen = false; // whether the path's pen is at prev
    for (const p of points) {
      const c = cam.view(p);
      if (prev && (prev[2] >= NEAR || c[2] >= NEAR)) {
        const [a, b] = clipSegment(prev, c);
        const from = cam.project(a);
        const to = cam.project(b);
        if (!pen || a !== prev) ctx.moveTo(from[0], from[1]);
        ctx.lineTo(to[0], to[1]);
        pen = b === c;
      } else {
        pen = false;
      }
      prev = c;
    }
    ctx.strokeStyle = style;
    ctx.lineWidth = width;
    ctx.stroke();
  }

  // The part of segment a–b in front of the near plane (at least one end is).
  function clipSegment(a, b) {
    const cut = (p, q) => {
      const s = (NEAR - p[2]) / (q[2] - p[2]);
      return [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1]), NEAR];
    };
    if (a[2] < NEAR) return [cut(a, b), b];
    if (b[2] < NEAR) return [a, cut(b, a)];
    return [a, b];
  }

  // Turns solids (posed in the world by `at`) into paint items: faces facing the camera and
  // balls, each with its depth for sorting.
  function paintSolid(items, cam, solid, at) {
    if (!solid.mesh) {
      const c = cam.view(at.p);
      if (c[2] > NEAR + solid.radius) {
        const s = cam.project(c);
        items.push({ depth: c[2], ball: true, x: s[0], y: s[1], r: (cam.f * solid.radius) / c[2], color: solid.color });
      }
      return;
    }
    const world = solid.mesh.verts.map((v) => apply(at, v));
    const view = world.map((p) => cam.view(p));
    for (const face of solid.mesh.faces) {
      const centre = scale(face.reduce((s, k) => add(s, world[k]), [0, 0, 0]), 1 / face.length);
      let n = normalize(cross(sub(world[face[1]], world[face[0]]), sub(world[face[2]], world[face[0]])));
      // Convex meshes: the outward normal points away from the solid's centre.
      if (dot(n, sub(centre, at.p)) < 0) n = scale(n, -1);
      if (dot(n, sub(cam.eye, centre)) <= 0) continue;
      const pts = clipNear(face.map((k) => view[k])).map((p) => cam.project(p));
      if (pts.length < 3) continue;
      const depth = face.reduce((s, k) => s + view[k][2], 0) / face.length;
      items.push({ depth, pts, fill: rgb(solid.color, 0.62 + 0.4 * Math.max(0, dot(n, LIGHT))) });
    }
  }

  function paintItems(ctx, cam, items) {
    items.sort((a, b) => b.depth - a.depth);
    // Where the light comes from on the screen, for the balls' highlights.
    const lx = dot(LIGHT, cam.right);
    const ly = -dot(LIGHT, cam.up);
    ctx.lineJoin = "round";
    for (const it of items) {
      if (it.ball) {
        const g = ctx.createRadialGradient(it.x + lx * it.r * 0.45, it.y + ly * it.r * 0.45, it.r * 0.1, it.x, it.y, it.r);
        g.addColorStop(0, rgb(it.color, 1.08));
        g.addColorStop(1, rgb(it.color, 0.58));
        ctx.beginPath();
        ctx.arc(it.x, it.y, Math.max(it.r, 0.5), 0, 2 * Math.PI);
        ctx.fillStyle = g;
        ctx.fill();
        continue;
      }
      ctx.beginPath();
      trace(ctx, it.pts);
      ctx.fillStyle = it.fill;
      ctx.fill();
      if (!it.translucent) {
        // The same colour around the edge closes the hairline seams between faces.
        ctx.strokeStyle = it.fill;
        ctx.lineWidth = 0.75;
        ctx.stroke();
      }
    }
  }

  // A light shadow straight below the solids: the ground outlines of their faces (but the
  // vertical ones, which have none) and of their balls, filled once as one shape; each outline
  // is wound the same way, so where they overlap they do not cancel.
  function drawShadow(ctx, cam, posed) {
    ctx.beginPath();
    const flat = (p) => [p[0], p[1], 0.002];
    for (const { solid, at } of posed) {
      const loops = !solid.mesh
        ? [circle(at.p[0], at.p[1], solid.radius, 14)]
        : solid.mesh.faces
            .map((face) => face.map((k) => apply(at, solid.mesh.verts[k])))
            .filter((w) => cross(sub(w[1], w[0]), sub(w[2], w[0]))[2] !== 0)
            .map((w) => w.map(flat));
      for (const loop of loops) {
        const pts = onScreen(cam, loop);
        let area = 0;
        pts.forEach((p, i) => (area += p[0] * pts[(i + 1) % pts.length][1] - pts[(i + 1) % pts.length][0] * p[1]));
        trace(ctx, area < 0 ? pts.reverse() : pts);
      }
    }
    ctx.fillStyle = "rgba(24, 44, 24, 0.2)";
    ctx.fill("nonzero");
  }

  // ---------------------------------------------------------------------------------------
  // Plots of joint angles over the whole run: the curves are drawn once into an offscreen
  // canvas; each frame only copies it and draws the cursor.

  function niceStep(span) {
    const raw = span / 3;
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    return [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw);
  }

  function makePlot(rec, k, onSeek) {
    const joint = rec.joints[k];
    const root = el("div", "plot");
    const head = el("div", "plot-head");
    const range = joint.min !== null && joint.max !== null ? "range " + joint.min + "° … " + joint.max + "°" : "range unknown";
    head.append(el("span", "plot-name", joint.name), el("span", "plot-range", range));
    const value = el("span", "plot-value", "");
    head.append(value);
    const canvas = el("canvas");
    root.append(head, canvas);

    const measured = rec.angles.map((a) => a[k]);
    const targets = rec.targets ? rec.targets.map((a) => a[k]) : null;
    const all = measured.concat(targets || []).filter((v) => v !== null);
    let lo = all.length ? Math.min(...all) : joint.min !== null ? joint.min : -1;
    let hi = all.length ? Math.max(...all) : joint.max !== null ? joint.max : 1;
    const pad = Math.max((hi - lo) * 0.12, 2);
    lo -= pad;
    hi += pad;
    const t0 = rec.n ? rec.t[0] : 0;
    const span = rec.n > 1 && rec.t[rec.n - 1] > t0 ? rec.t[rec.n - 1] - t0 : 1;
    const box = { left: 34, right: 6, top: 4, bottom: 14 };
    const layer = document.createElement("canvas");
    let size = { w: 0, h: 0, dpr: 1 };

    const xOf = (t) => box.left + ((t - t0) / span) * (size.w - box.left - box.right);
    const yOf = (v) => box.top + ((hi - v) / (hi - lo)) * (size.h - box.top - box.bottom);

    function curve(ctx, values) {
      ctx.beginPath();
      let pen = false;
      values.forEach((v, i) => {
        if (v === null) return (pen = false);
        const x = xOf(rec.t[i]);
        const y = yOf(v);
        pen ? ctx.lineTo(x, y) : ctx.moveTo(x, y);
        pen = true;
      });
      ctx.stroke();
    }

    // The parts that do not change with the time: grid, limits, events, curves.
    function drawLayer() {
      const ctx = layer.getContext("2d");
      ctx.setTransform(size.dpr, 0, 0, size.dpr, 0, 0);
      ctx.clearRect(0, 0, size.w, size.h);
      ctx.font = "10px system-ui, sans-serif";
      ctx.textBaseline = "middle";
      ctx.textAlign = "right";
      const step = niceStep(hi - lo);
      for (let i = Math.ceil(lo / step); i * step <= hi; i++) {
        const v = i * step;
        ctx.fillStyle = v === 0 ? "#c9ced8" : "#eceef2";
        ctx.fillRect(box.left, Math.round(yOf(v)), size.w - box.left - box.right, 1);
        ctx.fillStyle = MUTED;
        ctx.fillText(Math.round(v) + "°", box.left - 4, yOf(v));
      }
      ctx.textAlign = "center";
      ctx.textBaseline = "alphabetic";
      const tStep = niceStep(span);
      for (let i = Math.ceil(t0 / tStep); i * tStep <= t0 + span + 1e-9; i++) {
        const t = i * tStep;
        ctx.fillText(+t.toFixed(2) + " s", Math.min(xOf(t), size.w - 16), size.h - 2);
      }
      ctx.setLineDash([2, 3]);
      ctx.lineWidth = 1;
      ctx.strokeStyle = "rgba(214, 69, 58, 0.55)";
      for (const limit of [joint.min, joint.max]) {
        if (limit !== null && limit > lo && limit < hi) {
          ctx.beginPath();
          ctx.moveTo(box.left, yOf(limit));
          ctx.lineTo(size.w - box.right, yOf(limit));
          ctx.stroke();
        }
      }
      ctx.setLineDash([]);
      for (const e of rec.events) {
        if (e.t < t0 || e.t > t0 + span) continue;
        ctx.fillStyle = KINDS[e.kind].color;
        ctx.globalAlpha = 0.55;
        ctx.fillRect(Math.round(xOf(e.t)), box.top, 1, size.h - box.top - box.bottom);
        ctx.globalAlpha = 1;
      }
      ctx.lineJoin = "round";
      if (targets) {
        ctx.setLineDash([4, 3]);
        ctx.strokeStyle = INK;
        ctx.lineWidth = 1.1;
        curve(ctx, targets);
        ctx.setLineDash([]);
      }
      ctx.strokeStyle = ACCENT;
      ctx.lineWidth = 1.6;
      curve(ctx, measured);
      if (!all.length) {
        ctx.fillStyle = MUTED;
        ctx.fillText("no angles recorded", (box.left + size.w) / 2, size.h / 2);
      }
    }

    function resize() {
      const dpr = window.devicePixelRatio || 1;
      size = { w: canvas.clientWidth, h: canvas.clientHeight, dpr };
      for (const c of [canvas, layer]) {
        c.width = Math.max(1, Math.round(size.w * dpr));
        c.height = Math.max(1, Math.round(size.h * dpr));
      }
      drawLayer();
    }

    function draw(frame) {
      const ctx = canvas.getContext("2d");
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.clearRect(0, 0, canvas.width, canvas.height);
      ctx.drawImage(layer, 0, 0);
      const v = rec.n ? measured[frame] : null;
      value.textContent = v === null ? "—" : v.toFixed(1) + "°";
      if (!rec.n) return;
      ctx.setTransform(size.dpr, 0, 0, size.dpr, 0, 0);
      const x = Math.round(xOf(rec.t[frame])) + 0.5;
      ctx.strokeStyle = INK;
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(x, box.top);
      ctx.lineTo(x, size.h - box.bottom);
      ctx.stroke();
      if (v !== null) {
        ctx.fillStyle = ACCENT;
        ctx.beginPath();
        ctx.arc(x, yOf(v), 3, 0, 2 * Math.PI);
        ctx.fill();
      }
    }

    // A click, or a drag, on the plot seeks to the time under the pointer.
    const seekAt = (ev) => {
      const r = canvas.getBoundingClientRect();
      onSeek(t0 + ((ev.clientX - r.left - box.left) / (r.width - box.left - box.right)) * span);
    };
    canvas.addEventListener("pointerdown", (ev) => {
      canvas.setPointerCapture(ev.pointerId);
      seekAt(ev);
    });
    canvas.addEventListener("pointermove", (ev) => {
      if (canvas.hasPointerCapture(ev.pointerId)) seekAt(ev);
    });

    return { root, resize, draw };
  }

  // The record joints whose measured angle moved most, in record order.
  function mostMoving(rec, count) {
    const moved = rec.joints.map((_, k) => {
      const v = rec.angles.map((a) => a[k]).filter((a) => a !== null);
      return { k, range: v.length ? Math.max(...v) - Math.min(...v) : -1 };
    });
    moved.sort((a, b) => b.range - a.range || a.k - b.k);
    return moved.slice(0, count).map((m) => m.k).sort((a, b) => a - b);
  }

  // ---------------------------------------------------------------------------------------
  // Page helpers.

  function el(tag, cls, content) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (content !== undefined) e.textContent = content;
    return e;
  }
  function $(id) { return document.getElementById(id); }
  function seconds(t) { return t.toFixed(2) + " s"; }

  // The last frame at or before time t (the first if t is before it, or not a number).
  function frameAt(rec, t) {
    let lo = 0;
    let hi = rec.n - 1;
    if (hi < 0 || !(t >= rec.t[0])) return 0;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (rec.t[mid] <= t) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  function showHeader(rec) {
    $("heading").textContent = rec.title;
    const facts = [
      ["producer", rec.producer],
      ["server", rec.server],
      ["robot", rec.robot],
      ["duration", rec.n ? seconds(rec.t[rec.n - 1]) : "—"],
      ["frames", String(rec.n)],
    ];
    for (const [name, value] of facts) {
      const d = el("div");
      d.append(el("dt", "", name), el("dd", "", value));
      $("facts").append(d);
    }
  }

  function showFailure(message) {
    $("heading").textContent = document.title || "mdlc record";
    $("viewer").hidden = true;
    $("failure").hidden = false;
    $("failure-text").textContent = message;
  }

  // ---------------------------------------------------------------------------------------
  // The viewer: state, rendering on demand, playback and input.

  function makeViewer(rec) {
    const pose = rec.model ? makeKinematics(rec.model, rec.joints) : null;
    const robot = rec.model
      ? robotSolids(rec.model)
      : [{ body: 0, solids: [{ mesh: boxMesh(0.05, 0.05, 0.1), offset: { p: [0, 0, 0], q: [1, 0, 0, 0] }, color: COLORS.torso }] }];
    const height = rec.model ? standingHeight(robot, pose) : 0.5;
    const ballSolid = { radius: rec.field.ball_radius, color: COLORS.ball };
    const ground = groundLayers(rec.field);
    const goals = goalSolids(rec.field);
    const path = rec.torso.map((p, k) => (rec.torsoKnown[k] ? { k, at: [p.p[0], p.p[1], 0.003] } : null)).filter((p) => p);
    const canvas = $("scene");
    // clock: the playback time (s), which runs between frames at slow speeds; pending: a
    // redraw is asked for.
    const state = { frame: 0, playing: false, speed: 1, clock: 0, lastTick: null, follow: true, orbit: null, pending: false, size: { w: 0, h: 0 } };
    let plots = [];

    // Body poses at a frame, or null when there is nothing to pose (no frame, no torso pose).
    function posesAt(k) {
      const torso = rec.n ? rec.torso[k] : null;
      if (!torso) return null;
      return pose ? pose(torso, rec.angles[k]) : [torso];
    }

    // The default view: from the robot's front left, about three standing heights away.
    function defaultOrbit() {
      const torso = rec.n ? rec.torso[state.frame] : null;
      let heading = 0;
      if (torso && rec.model) {
        const forward = qrot(qmul(torso.q, rec.model.rootTurn), [1, 0, 0]);
        if (Math.hypot(forward[0], forward[1]) > 1e-6) heading = Math.atan2(forward[1], forward[0]);
      }
      return { yaw: heading + 40 * DEG, pitch: 20 * DEG, dist: 3 * height, target: followTarget() || [0, 0, height * 0.45] };
    }
    function followTarget() {
      const torso = rec.n ? rec.torso[state.frame] : null;
      return torso ? [torso.p[0], torso.p[1], height * 0.45] : null;
    }
    function camera() {
      if (state.follow) state.orbit.target = followTarget() || state.orbit.target;
      return makeCamera(state.orbit, state.size.w, state.size.h);
    }

    function drawScene() {
      const ctx = canvas.getContext("2d");
      const dpr = window.devicePixelRatio || 1;
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      const cam = camera();
      const sky = ctx.createLinearGradient(0, 0, 0, state.size.h);
      sky.addColorStop(0, "#e6edf3");
      sky.addColorStop(1, "#f7f9fa");
      ctx.fillStyle = sky;
      ctx.fillRect(0, 0, state.size.w, state.size.h);
      drawGround(ctx, cam, ground);
      strokePath(ctx, cam, path.map((p) => p.at), "rgba(47, 111, 237, 0.28)", 1.5);
      strokePath(ctx, cam, path.filter((p) => p.k <= state.frame).map((p) => p.at), "rgba(47, 111, 237, 0.9)", 2.5);

      const posed = [];
      const poses = posesAt(state.frame);
      if (poses) {
        for (const part of robot) for (const s of part.solids) posed.push({ solid: s, at: compose(poses[part.body], s.offset) });
      }
      const ball = rec.ball && rec.n ? rec.ball[state.frame] : null;
      if (ball) posed.push({ solid: ballSolid, at: { p: ball, q: [1, 0, 0, 0] } });
      drawShadow(ctx, cam, posed);

      const items = [];
      for (const s of goals.solids) paintSolid(items, cam, s, s.offset);
      for (const net of goals.nets) {
        const view = net.map((p) => cam.view(p));
        const pts = onScreen(cam, net);
        const depth = view.reduce((s, p) => s + p[2], 0) / view.length;
        if (pts.length > 2) items.push({ depth, pts, fill: "rgba(255,255,255,0.22)", translucent: true });
      }
      for (const { solid, at } of posed) paintSolid(items, cam, solid, at);
      paintItems(ctx, cam, items);
    }

    function render() {
      drawScene();
      for (const p of plots) p.draw(state.frame);
      const end = rec.n ? rec.t[rec.n - 1] : 0;
      $("clock").textContent = seconds(rec.n ? rec.t[state.frame] : 0) + " / " + seconds(end);
      markCurrentEvent();
    }

    // Redraws on the next animation frame, once however often something changes before it.
    function invalidate() {
      if (state.pending) return;
      state.pending = true;
      requestAnimationFrame(tick);
    }
    function tick(now) {
      state.pending = false;
      if (state.playing) {
        if (state.lastTick !== null) state.clock += ((now - state.lastTick) / 1000) * state.speed;
        state.lastTick = now;
        const end = rec.t[rec.n - 1];
        setFrame(frameAt(rec, Math.min(state.clock, end)));
        if (state.clock >= end) pause();
      }
      render();
      if (state.playing) invalidate();
    }

    function setFrame(k) {
      state.frame = Math.max(0, Math.min(rec.n - 1, k));
      $("scrubber").value = String(state.frame);
    }
    // Goes to frame k and draws it now; playback goes on from there.
    function seekFrame(k) {
      setFrame(k);
      state.clock = rec.n ? rec.t[state.frame] : 0;
      render();
    }
    function seek(t) {
      seekFrame(frameAt(rec, Number(t)));
    }

    function play() {
      if (rec.n < 2 || state.playing) return;
      if (state.frame >= rec.n - 1) setFrame(0);
      state.clock = rec.t[state.frame];
      state.playing = true;
      state.lastTick = null;
      showPlaying();
      invalidate();
    }
    function pause() {
      state.playing = false;
      showPlaying();
    }
    function showPlaying() {
      const button = $("play");
      button.classList.toggle("playing", state.playing);
      button.title = state.playing ? "Pause (Space)" : "Play (Space)";
      button.setAttribute("aria-label", state.playing ? "Pause" : "Play");
    }

    function resizeScene() {
      const dpr = window.devicePixelRatio || 1;
      state.size = { w: canvas.clientWidth, h: canvas.clientHeight };
      canvas.width = Math.max(1, Math.round(state.size.w * dpr));
      canvas.height = Math.max(1, Math.round(state.size.h * dpr));
    }

    // --- the joint plots and their choice
    function choosePlots(chosen) {
      const box = $("plots");
      box.replaceChildren();
      plots = chosen.map((k) => makePlot(rec, k, seek));
      for (const p of plots) box.append(p.root);
      if (!plots.length) box.append(el("p", "empty", rec.joints.length ? "No joint chosen." : "The record has no joints."));
      for (const p of plots) p.resize();
      $("choose-summary").textContent = "Choose joints (" + chosen.length + " of " + rec.joints.length + " shown)";
    }
    function buildChoice() {
      const boxes = rec.joints.map((j) => {
        const input = el("input");
        input.type = "checkbox";
        const label = el("label");
        label.title = j.name;
        label.append(input, document.createTextNode(j.name));
        $("choice").append(label);
        return input;
      });
      for (const k of mostMoving(rec, 4)) boxes[k].checked = true;
      const chosen = () => boxes.map((b, k) => (b.checked ? k : -1)).filter((k) => k >= 0);
      $("choice").addEventListener("change", () => {
        choosePlots(chosen());
        render();
      });
      choosePlots(chosen());
    }

    // --- events: markers under the scrubber and the list
    let eventItems = [];
    let currentEvent = -1;
    function buildEvents() {
      const marks = $("marks");
      const last = Math.max(1, rec.n - 1);
      const listBox = $("events");
      eventItems = rec.events.map((e) => {
        const says = seconds(e.t) + " · " + e.kind + (e.label ? ": " + e.label : "");
        const mark = el("span", "mark " + e.kind);
        const at = frameAt(rec, e.t) / last;
        mark.style.left = "calc(" + THUMB / 2 + "px + (100% - " + THUMB + "px) * " + at + ")";
        mark.title = says + " (" + KINDS[e.kind].says + ")";
        mark.addEventListener("click", () => seek(e.t));
        marks.append(mark);
        const item = el("li");
        const button = el("button");
        button.type = "button";
        button.append(el("span", "time", seconds(e.t)), el("span", "kind " + e.kind, e.kind), el("span", "label", e.label));
        button.addEventListener("click", () => seek(e.t));
        item.append(button);
        listBox.append(item);
        return item;
      });
      if (!eventItems.length) listBox.append(el("li", "none", "No events were recorded."));
    }
    // Highlights the last event at or before the current time.
    function markCurrentEvent() {
      const t = rec.n ? rec.t[state.frame] : -Infinity;
      let k = -1;
      while (k + 1 < rec.events.length && rec.events[k + 1].t <= t) k++;
      if (k === currentEvent) return;
      if (currentEvent >= 0) eventItems[currentEvent].classList.remove("now");
      if (k >= 0) eventItems[k].classList.add("now");
      currentEvent = k;
    }

    // --- input
    function bindControls() {
      const scrubber = $("scrubber");
      scrubber.max = String(Math.max(0, rec.n - 1));
      scrubber.disabled = rec.n < 2;
      $("play").disabled = rec.n < 2;
      scrubber.addEventListener("input", () => seekFrame(Number(scrubber.value)));
      $("play").addEventListener("click", () => (state.playing ? pause() : play()));
      $("speed").addEventListener("change", (ev) => (state.speed = Number(ev.target.value) || 1));
      $("follow").addEventListener("change", (ev) => {
        state.follow = ev.target.checked;
        invalidate();
      });
      $("reset").addEventListener("click", () => {
        state.orbit = defaultOrbit();
        invalidate();
      });
      document.addEventListener("keydown", onKey);
      window.addEventListener("resize", () => {
        resizeScene();
        for (const p of plots) p.resize();
        render();
      });
      bindOrbit();
    }

    // Space plays or pauses; arrows step a frame, Home and End go to the ends. A focused
    // scrubber handles arrows and Home/End itself (its 'input' event seeks); other inputs keep
    // all their keys, and buttons Space, which presses them.
    function onKey(ev) {
      const target = ev.target instanceof Element ? ev.target : null;
      const onScrubber = target === $("scrubber");
      if ((target && !onScrubber && target.closest("input, select, textarea")) || ev.altKey || ev.ctrlKey || ev.metaKey) return;
      if (ev.key === " " && !(target && target.closest("button, summary, a"))) {
        state.playing ? pause() : play();
      } else if (!onScrubber && (ev.key === "ArrowLeft" || ev.key === "ArrowRight")) {
        seekFrame(state.frame + (ev.key === "ArrowRight" ? 1 : -1));
      } else if (!onScrubber && (ev.key === "Home" || ev.key === "End")) {
        seekFrame(ev.key === "Home" ? 0 : rec.n - 1);
      } else {
        return;
      }
      ev.preventDefault();
    }

    // Dragging turns the camera about its target; the wheel moves it nearer or farther.
    function bindOrbit() {
      let drag = null;
      canvas.addEventListener("pointerdown", (ev) => {
        canvas.setPointerCapture(ev.pointerId);
        canvas.classList.add("dragging");
        drag = { x: ev.clientX, y: ev.clientY, yaw: state.orbit.yaw, pitch: state.orbit.pitch };
      });
      canvas.addEventListener("pointermove", (ev) => {
        if (!drag) return;
        state.orbit.yaw = drag.yaw - (ev.clientX - drag.x) * 0.008;
        state.orbit.pitch = Math.max(2 * DEG, Math.min(88 * DEG, drag.pitch + (ev.clientY - drag.y) * 0.008));
        invalidate();
      });
      const end = () => {
        drag = null;
        canvas.classList.remove("dragging");
      };
      canvas.addEventListener("pointerup", end);
      canvas.addEventListener("pointercancel", end);
      canvas.addEventListener(
        "wheel",
        (ev) => {
          ev.preventDefault();
          const px = ev.deltaY * (ev.deltaMode === 1 ? 16 : 1); // lines (Firefox) as pixels
          state.orbit.dist = Math.max(0.2, Math.min(80, state.orbit.dist * Math.exp(px * 0.001)));
          invalidate();
        },
        { passive: false },
      );
    }

    function note() {
      if (!rec.n) return "no frames in this record";
      if (!rec.model) return "no model of " + rec.robot + ": the torso only";
      if (!rec.torso[0]) return "no torso pose in this record: the robot is not shown";
      return null;
    }

    // --- start
    showHeader(rec);
    const message = note();
    $("note").hidden = message === null;
    $("note").textContent = message || "";
    state.orbit = defaultOrbit();
    buildEvents();
    bindControls();
    buildChoice();
    resizeScene();
    render();

    return {
      frame: () => state.frame,
      time: () => (rec.n ? rec.t[state.frame] : 0),
      seek,
      bodies() {
        const poses = rec.model && posesAt(state.frame);
        return poses ? rec.model.bodies.map((b, i) => ({ name: b.name, pos: poses[i].p.slice() })) : [];
      },
      screen(name) {
        const i = rec.model ? rec.model.bodies.findIndex((b) => b.name === name) : -1;
        const poses = i >= 0 && posesAt(state.frame);
        if (!poses) return null;
        const cam = camera();
        const c = cam.view(poses[i].p);
        if (c[2] < NEAR) return null;
        const s = cam.project(c);
        return s[0] >= 0 && s[1] >= 0 && s[0] <= cam.width && s[1] <= cam.height ? s : null;
      },
      playing: () => state.playing,
      play,
      pause,
    };
  }

  // ---------------------------------------------------------------------------------------
  // The API. Until the record is shown (and if it cannot be) it answers as an empty viewer.

  const api = {
    ready: false,
    loadMs: null,
    error: null,
    frames: 0,
    frame: () => 0,
    time: () => 0,
    seek() {},
    bodies: () => [],
    screen: () => null,
    playing: () => false,
    play() {},
    pause() {},
  };
  window.mdlcView = api;

  function start() {
    try {
      const rec = readRecord();
      const viewer = makeViewer(rec);
      Object.assign(api, viewer, { frames: rec.n, loadMs: performance.now(), ready: true });
      // A link to a moment of the run: page.html#t=2.5 opens at 2.5 s.
      const at = /^#t=([0-9.]+)$/.exec(window.location.hash);
      if (at) viewer.seek(Number(at[1]));
    } catch (e) {
      // A record that cannot be shown says why on the page; so does a failure of ours, which
      // must not leave a half-built viewer behind.
      api.error = e instanceof RecordError ? e.message : "The viewer failed on this record: " + e.message;
      showFailure(api.error);
    }
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
