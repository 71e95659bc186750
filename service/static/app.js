// The robot page: pick or paste a chain, move its joints, see its frames in 3D and its
// matrices. Every number shown comes from the service's API; this file computes no
// kinematics (it only places what /v1/geometry returns).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { TransformControls } from "three/addons/controls/TransformControls.js";
import { CSS2DObject, CSS2DRenderer } from "three/addons/renderers/CSS2DRenderer.js";

const $ = (id) => document.getElementById(id);
const DEG = 180 / Math.PI;
const PRISMATIC_RANGE = 1.0; // m, each way, where a prismatic joint has no limits
const AXIS_COLOURS = [0xc1121f, 0x1a7431, 0x1f4fa8];
const ERROR_FIELDS = { robot: "robot-error", chain: "chain-error", q: "q-error",
  frame: "pair-error", wrt: "pair-error", format: "report-error", answers: "check-error",
  files: "grade-error", zip: "grade-error",
  goal: "ik-error", limits: "ik-error", mask: "ik-error" };

const state = {
  source: { robot: "assignment2" }, // the request's chain part: {robot} or {chain}
  info: null, // /v1/chain's answer: frames, joints, joint_types, limits, q
  q: [], // radians and metres, as the API takes them
  units: "deg",
  generation: 0, // answers of superseded requests are dropped
};

// ---- the API ---------------------------------------------------------------------------

class ApiError extends Error {
  constructor(status, detail) {
    super(typeof detail === "string" ? detail : `HTTP ${status}`);
    this.status = status;
    this.detail = Array.isArray(detail) ? detail : [{ loc: ["body"], msg: String(detail) }];
  }
}

async function post(path, body, accept = "json") {
  const response = await fetch(path, {
    method: "POST",
    headers: { "content-type": "application/json" },
    body: JSON.stringify(body),
  });
  if (!response.ok) {
    let detail = `HTTP ${response.status}`;
    try {
      detail = (await response.json()).detail;
    } catch {
      // not JSON: keep the status
    }
    throw new ApiError(response.status, detail);
  }
  if (accept === "blob") return response.blob();
  return response.json();
}

function clearErrors() {
  for (const id of new Set(Object.values(ERROR_FIELDS))) {
    $(id).hidden = true;
    $(id).textContent = "";
  }
}

// Each problem is shown next to the field its `loc` names (body.chain... at the chain).
function showError(error, fallback = "chain-error") {
  const items = error instanceof ApiError ? error.detail : [{ loc: [], msg: error.message }];
  for (const item of items) {
    const loc = item.loc || [];
    const field = loc[0] === "body" ? loc[1] : loc[0];
    const target = $(ERROR_FIELDS[field] || fallback);
    const where = loc.filter((part) => part !== "body").join(".");
    target.textContent += `${where ? `${where}: ` : ""}${item.msg}\n`;
    target.hidden = false;
  }
}

// ---- the chain -------------------------------------------------------------------------

// A DH table as JSON ({rows}, or a list of rows) or as text rows "a alpha d theta joint".
function parseDH(text) {
  const trimmed = text.trim();
  if (trimmed.startsWith("{") || trimmed.startsWith("[")) {
    const value = JSON.parse(trimmed);
    return Array.isArray(value) ? { rows: value } : value;
  }
  const rows = [];
  for (const line of trimmed.split("\n")) {
    const words = line.split("#")[0].trim().split(/[\s,]+/).filter(Boolean);
    if (words.length === 0) continue;
    if (words.length !== 5 || words.slice(0, 4).some((w) => Number.isNaN(Number(w)))) {
      throw new Error(`DH row "${line.trim()}": expected "a alpha d theta joint"`);
    }
    const [a, alpha, d, theta] = words.slice(0, 4).map(Number);
    const joint = { r: "revolute", p: "prismatic", 0: 0, 1: 1 }[words[4].toLowerCase()[0]]
      ?? words[4];
    rows.push({ a, alpha, d, theta, joint });
  }
  return { rows };
}

function chainFromText(format, text) {
  if (!text.trim()) throw new Error("the chain definition is empty");
  if (format === "urdf") return { urdf: text };
  if (format === "mjcf") return { mjcf: text };
  if (format === "dh") return { dh: parseDH(text) };
  const value = JSON.parse(text);
  return value.chain ?? value; // a whole request body, or the chain alone
}

async function useSource(source) {
  clearErrors();
  document.body.dataset.pending = "true";
  const info = await post("/v1/chain", source);
  state.source = source;
  state.info = info;
  scene.clearWorkspace(); // a map belongs to the chain it was made of
  $("workspace-status").textContent = "";
  state.q = info.q.slice();
  buildJointControls();
  buildFrameMenus();
  fillCheckFrames();
  checkFieldsShown();
  scene.build(info.frames);
  scene.fit = true;
  await refresh();
}

// ---- joints ----------------------------------------------------------------------------

function jointRange(k) {
  const name = state.info.joints[k];
  const limits = (state.info.limits || {})[name] || {};
  const prismatic = state.info.joint_types[k] === "prismatic";
  const span = prismatic ? PRISMATIC_RANGE : Math.PI;
  return {
    prismatic,
    lower: limits.lower ?? -span,
    upper: limits.upper ?? span,
  };
}

function shown(k, value) {
  return jointRange(k).prismatic || state.units === "rad" ? value : value * DEG;
}

function fromShown(k, value) {
  return jointRange(k).prismatic || state.units === "rad" ? value : value / DEG;
}

function buildJointControls() {
  const box = $("joints");
  box.replaceChildren();
  state.info.joints.forEach((name, k) => {
    const { prismatic, lower, upper } = jointRange(k);
    const unit = prismatic ? "m" : state.units === "deg" ? "°" : "rad";
    const row = document.createElement("div");
    row.className = "joint";
    row.dataset.frame = String(state.info.frames.indexOf(name));
    const label = document.createElement("label");
    label.htmlFor = `q-${k}`;
    const named = name === String(k + 1) ? "" : ` ${name}`;  // "q1 (°)", not "q1 1 (°)"
    label.textContent = `q${k + 1}${named} (${unit})`;
    const slider = document.createElement("input");
    Object.assign(slider, { type: "range", id: `q-${k}`, min: shown(k, lower),
      max: shown(k, upper), step: prismatic || state.units === "rad" ? 0.0001 : 0.01 });
    const number = document.createElement("input");
    Object.assign(number, { type: "number", id: `qn-${k}`, step: "any" });
    number.setAttribute("aria-label", `q${k + 1}${named} value (${unit})`);
    const set = (value, from) => {
      if (!Number.isFinite(value)) return;
      state.q[k] = fromShown(k, value);
      if (from !== slider) slider.value = String(value);
      if (from !== number) number.value = String(Number(value.toFixed(6)));
      schedule();
    };
    slider.addEventListener("input", () => set(Number(slider.value), slider));
    number.addEventListener("change", () => set(Number(number.value), number));
    slider.value = String(shown(k, state.q[k]));
    number.value = String(Number(shown(k, state.q[k]).toFixed(6)));
    row.append(label, slider, number);
    box.append(row);
  });
}

function setQ(values) {
  state.q = values.slice();
  buildJointControls();
  schedule();
}

// ---- the 3D view -----------------------------------------------------------------------

class Scene {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    this.renderer.setClearColor(0xffffff);
    container.append(this.renderer.domElement);
    this.labels = new CSS2DRenderer();
    Object.assign(this.labels.domElement.style, { position: "absolute", top: "0", left: "0",
      pointerEvents: "none" });
    container.append(this.labels.domElement);
    this.scene = new THREE.Scene();
    this.perspective = new THREE.PerspectiveCamera(45, 1, 0.001, 1000);
    this.orthographic = new THREE.OrthographicCamera(-1, 1, 1, -1, -1000, 1000);
    for (const camera of [this.perspective, this.orthographic]) camera.up.set(0, 0, 1);
    this.camera = this.perspective;
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener("change", () => this.render());
    this.world = new THREE.Group();
    this.scene.add(this.world);
    const grid = new THREE.GridHelper(2, 20, 0xb0b0b0, 0xe0e0e0);
    grid.rotation.x = Math.PI / 2; // the base's x-y plane
    this.scene.add(grid, this.triad(0.15, null));
    this.frames = [];
    this.extent = 1;
    this.center = new THREE.Vector3();
    this.radius = 1;
    this.view = "perspective";
    this.target = this.triad(0.12, null); // the IK goal, dragged by the gizmo
    this.target.visible = false;
    this.scene.add(this.target);
    this.onTargetMoved = null;
    this.gizmo = null;
    new ResizeObserver(() => this.resize()).observe(container);
  }

  // The gizmo that drags the IK target (translation), on or off.
  setDraggable(on) {
    if (on && !this.gizmo) {
      this.gizmo = new TransformControls(this.camera, this.renderer.domElement);
      this.gizmo.setSize(0.8);
      this.gizmo.attach(this.target);
      this.gizmo.addEventListener("dragging-changed", (event) => {
        this.controls.enabled = !event.value;
        if (!event.value && this.onTargetMoved) this.onTargetMoved();
      });
      this.gizmo.addEventListener("change", () => this.render());
      this.scene.add(this.gizmo.getHelper());
    } else if (!on && this.gizmo) {
      this.scene.remove(this.gizmo.getHelper());
      this.gizmo.detach();
      this.gizmo.dispose();
      this.gizmo = null;
      this.controls.enabled = true;
    }
    this.render();
  }

  // Place the target at the pose T (row-major 4x4), coloured by whether it was reached.
  placeTarget(T, reached) {
    this.target.visible = true;
    const m = new THREE.Matrix4().set(...T.flat());
    m.decompose(this.target.position, this.target.quaternion, new THREE.Vector3());
    this.target.scale.setScalar(this.extent);
    this.target.userData.reached = reached;
    this.render();
  }

  // The voxels of a workspace map as points, coloured by their largest manipulability.
  showWorkspace(centers, values, voxel) {
    this.clearWorkspace();
    const top = Math.max(...values, 1e-12);
    const positions = new Float32Array(centers.flat());
    const colours = new Float32Array(centers.length * 3);
    const colour = new THREE.Color();
    values.forEach((value, i) => {
      colour.setHSL((1 - value / top) * 0.66, 1, 0.5); // blue (low) to red (high)
      colours.set([colour.r, colour.g, colour.b], 3 * i);
    });
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute("color", new THREE.BufferAttribute(colours, 3));
    const material = new THREE.PointsMaterial({ size: voxel, vertexColors: true,
      transparent: true, opacity: 0.35, depthWrite: false });
    this.cloud = new THREE.Points(geometry, material);
    this.scene.add(this.cloud);
    this.render();
  }

  clearWorkspace() {
    if (this.cloud) {
      this.scene.remove(this.cloud);
      this.cloud.geometry.dispose();
      this.cloud.material.dispose();
      this.cloud = null;
    }
    this.render();
  }

  showWorkspaceCloud(shown) {
    if (this.cloud) this.cloud.visible = shown;
    this.render();
  }

  // Where the target is drawn on the screen (CSS pixels, from the view's top left).
  targetOnScreen() {
    const p = this.target.position.clone().project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return { x: rect.left + (p.x + 1) / 2 * rect.width, y: rect.top + (1 - p.y) / 2 * rect.height };
  }

  triad(length, name) {
    const group = new THREE.Group();
    AXIS_COLOURS.forEach((colour, axis) => {
      const direction = new THREE.Vector3().setComponent(axis, 1);
      group.add(new THREE.ArrowHelper(direction, new THREE.Vector3(), length, colour,
        0.2 * length, 0.1 * length));
    });
    if (name !== null) {
      const div = document.createElement("div");
      div.className = "frame-label";
      div.textContent = name;
      const label = new CSS2DObject(div);
      label.position.set(0.05 * length, 0.05 * length, 0.05 * length);
      group.add(label);
      group.userData.label = div;
    }
    return group;
  }

  build(names) {
    this.world.clear();
    for (const frame of this.frames) frame.userData.label?.remove();
    this.frames = names.map((name, k) => {
      const triad = this.triad(0.1, name);
      triad.userData.label.dataset.frame = String(k);
      triad.matrixAutoUpdate = false;
      this.world.add(triad);
      return triad;
    });
    // links as thin cylinders (WebGL draws lines 1 px wide whatever their width)
    const material = new THREE.MeshBasicMaterial({ color: 0x9a9a9a });
    const cylinder = new THREE.CylinderGeometry(1, 1, 1, 12); // unit: scaled per link
    this.links = names.slice(1).map(() => {
      const link = new THREE.Mesh(cylinder, material);
      this.world.add(link);
      return link;
    });
  }

  // Poses bTk from /v1/geometry (row-major 4x4 lists).
  update(poses) {
    const points = [];
    let extent = 0;
    poses.forEach((T, k) => {
      const m = new THREE.Matrix4().set(...T.flat());
      this.frames[k].matrix.copy(m);
      const p = new THREE.Vector3(T[0][3], T[1][3], T[2][3]);
      points.push(p);
      extent = Math.max(extent, p.length());
    });
    this.extent = Math.max(extent, 0.2);
    const box = new THREE.Box3().setFromPoints(points);
    this.center = box.getCenter(new THREE.Vector3());
    this.radius = Math.max(0.5 * box.getSize(new THREE.Vector3()).length(), 0.1);
    const size = 0.12 * this.extent;
    for (const frame of this.frames) {
      frame.matrix.multiply(new THREE.Matrix4().makeScale(size / 0.1, size / 0.1,
        size / 0.1));
    }
    const up = new THREE.Vector3(0, 1, 0);
    this.links.forEach((link, k) => {
      const along = new THREE.Vector3().subVectors(points[k + 1], points[k]);
      const length = along.length();
      link.visible = length > 1e-9;
      link.position.copy(points[k]).addScaledVector(along, 0.5);
      link.quaternion.setFromUnitVectors(up, along.normalize());
      link.scale.set(0.008 * this.extent, Math.max(length, 1e-9), 0.008 * this.extent);
    });
    if (this.fit) {
      this.fit = false;
      this.setView(this.view);
    }
    this.render();
  }

  highlight(index) {
    this.frames.forEach((frame, k) => {
      frame.userData.label.classList.toggle("highlight", k === index);
    });
  }

  setView(view) {
    this.view = view;
    const r = 2.6 * this.radius;
    const target = this.center;
    const offsets = { front: [0, -r, 0], side: [r, 0, 0], top: [0, 0, r],
      perspective: [0.9 * r, -0.9 * r, 0.7 * r] };
    this.camera = view === "perspective" ? this.perspective : this.orthographic;
    this.camera.position.copy(target).add(new THREE.Vector3(...offsets[view]));
    this.camera.up.set(0, view === "top" ? 1 : 0, view === "top" ? 0 : 1);
    this.controls.dispose();
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.copy(target);
    this.controls.enableRotate = view === "perspective";
    this.controls.addEventListener("change", () => this.render());
    if (this.gizmo) this.gizmo.camera = this.camera;
    this.resize();
  }

  resize() {
    const width = this.container.clientWidth;
    const height = this.container.clientHeight;
    this.renderer.setSize(width, height);
    this.labels.setSize(width, height);
    const aspect = width / Math.max(height, 1);
    this.perspective.aspect = aspect;
    this.perspective.updateProjectionMatrix();
    const half = 1.15 * this.radius;
    Object.assign(this.orthographic, { left: -half * aspect, right: half * aspect,
      top: half, bottom: -half });
    this.orthographic.updateProjectionMatrix();
    this.controls.update();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
  }
}

const scene = new Scene($("view"));

// ---- results ---------------------------------------------------------------------------

const format = (value) => (Math.abs(value) < 5e-5 ? 0 : value).toFixed(4);

function fillMatrix(table, matrix, rows = null, columns = null) {
  table.replaceChildren();
  if (columns) {
    const head = table.insertRow();
    head.append(document.createElement("th"));
    columns.forEach((name, k) => {
      const th = document.createElement("th");
      th.scope = "col";
      th.textContent = name;
      th.dataset.frame = String(state.info.frames.indexOf(state.info.joints[k]));
      head.append(th);
    });
  }
  matrix.forEach((row, i) => {
    const tr = table.insertRow();
    if (rows) {
      const th = document.createElement("th");
      th.scope = "row";
      th.textContent = rows[i];
      tr.append(th);
    }
    for (const value of row) tr.insertCell().textContent = format(value);
  });
}

function buildFrameMenus() {
  const frames = state.info.frames;
  for (const [id, chosen] of [["frame-a", Math.min(5, frames.length - 1)],
    ["frame-c", Math.min(3, frames.length - 1)]]) {
    const menu = $(id);
    menu.replaceChildren(...frames.map((name, k) => new Option(`${name}`, String(k),
      k === chosen, k === chosen)));
  }
}

function fillFrames(names, poses) {
  const body = $("frames").tBodies[0];
  body.replaceChildren();
  poses.forEach((T, k) => {
    const tr = body.insertRow();
    tr.dataset.frame = String(k);
    const th = document.createElement("th");
    th.scope = "row";
    th.textContent = names[k];
    tr.append(th);
    for (let i = 0; i < 3; i += 1) tr.insertCell().textContent = format(T[i][3]);
  });
}

function fillAnalysis(result) {
  const entries = [
    ["rank", `${result.rank} of ${Math.min(result.rows.length, state.q.length)}`
      + (result.singular ? " (singular)" : "")],
    ["manipulability", result.manipulability.all.toFixed(4)],
    ["condition number", result.condition_number === null ? "∞"
      : result.condition_number.toFixed(2)],
    ["singular values", result.singular_values.map((s) => s.toFixed(4)).join(", ")],
  ];
  if (result.coincident.length) {
    entries.push(["identical columns", result.coincident.map((g) => g.join(", ")).join("; ")]);
  }
  const list = $("analysis");
  list.replaceChildren();
  for (const [term, value] of entries) {
    const dt = document.createElement("dt");
    dt.textContent = term;
    const dd = document.createElement("dd");
    dd.textContent = value;
    dd.dataset.term = term;
    list.append(dt, dd);
  }
}

let timer = null; // a refresh scheduled and not yet started
function settledUnlessScheduled() { // "pending" ends with the last refresh, not an older one
  if (timer === null) delete document.body.dataset.pending;
}
function schedule() {
  document.body.dataset.pending = "true"; // cleared when the latest answer is shown
  clearTimeout(timer);
  timer = setTimeout(() => { timer = null; refresh(); }, 60);
}

async function refresh() {
  if (!state.info) { // no chain loaded (its load failed): nothing to compute
    settledUnlessScheduled();
    return;
  }
  const generation = ++state.generation;
  const base = { ...state.source, q: state.q };
  const last = state.info.frames.length - 1;
  $("status").textContent = "computing…";
  try {
    const [geometry, pair, analysis] = await Promise.all([
      post("/v1/geometry", { ...base, include: ["base_transforms"],
        jacobian: { frame: last, reference: $("jac-reference").value,
          rows: $("jac-rows").value } }),
      post("/v1/transform", { ...base, frame: Number($("frame-c").value),
        wrt: Number($("frame-a").value) }),
      post("/v1/analysis", base),
    ]);
    if (generation !== state.generation) return;
    clearErrors();
    const poses = geometry.base_transforms;
    state.poses = poses;
    scene.update(poses);
    fillMatrix($("bTe"), poses[last]);
    fillMatrix($("aTc"), pair.transform);
    $("aTc").setAttribute("aria-label", `${pair.wrt}T${pair.frame}`);
    const J = geometry.jacobian;
    fillMatrix($("jacobian"), J.matrix, J.rows, J.columns);
    fillFrames(geometry.base_frames, poses);
    fillAnalysis(analysis.analysis);
    $("status").textContent = `${state.info.robot ?? "chain"}: ${state.info.frames.length - 1}`
      + ` links, ${state.q.length} joints`;
  } catch (error) {
    if (generation !== state.generation) return;
    clearErrors();
    showError(error, "q-error");
    $("status").textContent = "";
  }
  settledUnlessScheduled(); // an answer shown while a newer refresh waits is not the last
}

// ---- wiring ----------------------------------------------------------------------------

async function loadRobots() {
  const robots = await (await fetch("/v1/robots")).json();
  const menu = $("robot");
  for (const robot of robots) {
    const option = new Option(robot.name, robot.name);  // the menu fits; the whole text below
    option.title = robot.description;
    menu.add(option);
  }
  menu.value = "assignment2";
  describeRobot();
}

function describeRobot() {
  const chosen = $("robot").selectedOptions[0];
  $("robot-description").textContent = chosen ? chosen.title : "";
}

async function download() {
  const fmt = $("report-format").value;
  try {
    $("report-error").hidden = true;
    const blob = await post("/v1/report", { ...state.source, q: state.q, format: fmt }, "blob");
    const link = document.createElement("a");
    link.href = URL.createObjectURL(blob);
    link.download = `report.${{ markdown: "md", latex: "tex", pdf: "pdf" }[fmt]}`;
    link.id = "report-link";
    document.body.append(link);
    link.click();
    setTimeout(() => { URL.revokeObjectURL(link.href); link.remove(); }, 60000);
  } catch (error) {
    showError(error, "report-error");
  }
}

// ---- inverse kinematics ----------------------------------------------------------------

const IK_FIELDS = ["ik-x", "ik-y", "ik-z", "ik-yaw", "ik-pitch", "ik-roll"];

// The goal typed in the fields as a 4x4 (row-major): Rz(yaw) Ry(pitch) Rx(roll), metres.
function typedGoal() {
  const [x, y, z, yaw, pitch, roll] = IK_FIELDS.map((id) => Number($(id).value));
  const R = new THREE.Matrix4().makeRotationFromEuler(new THREE.Euler(roll / DEG, pitch / DEG,
    yaw / DEG, "ZYX"));
  const e = R.elements; // column-major
  return [[e[0], e[4], e[8], x], [e[1], e[5], e[9], y], [e[2], e[6], e[10], z], [0, 0, 0, 1]];
}

function showGoal(T) {
  const euler = new THREE.Euler().setFromRotationMatrix(new THREE.Matrix4().set(...T.flat()),
    "ZYX");
  const values = [T[0][3], T[1][3], T[2][3], euler.z * DEG, euler.y * DEG, euler.x * DEG];
  IK_FIELDS.forEach((id, k) => { $(id).value = values[k].toFixed(k > 2 ? 1 : 4); });
}

function targetHere() {
  const T = state.poses[state.poses.length - 1];
  showGoal(T);
  scene.placeTarget(T, true);
}

let solving = false;

async function solveIK() {
  if (solving) return;
  solving = true;
  $("ik-error").hidden = true;
  $("ik-error").textContent = "";
  const goal = typedGoal();
  scene.placeTarget(goal, true);
  const body = { ...state.source, goal, q0: state.q };
  if ($("ik-position-only").checked) body.mask = [0, 0, 0, 1, 1, 1];
  try {
    const answer = await post("/v1/ik", body);
    const status = $("ik-status");
    status.className = answer.success ? "verdict correct" : "verdict wrong";
    status.textContent = answer.success
      ? `Reached: position error ${answer.position_error.toExponential(1)} m, angle error ${answer.angle_error.toExponential(1)} rad.`
      : !answer.reachable ? `Unreachable: ${answer.reason}. The closest pose found is shown.`
        : `Not reached within the limits: the closest pose found is shown (${answer.position_error.toFixed(4)} m off).`;
    scene.placeTarget(goal, answer.success);
    setQ(answer.q);
  } catch (error) {
    showError(error, "ik-error");
  } finally {
    solving = false;
  }
}

// ---- workspace -------------------------------------------------------------------------

let mapping = false;

async function mapWorkspace() {
  if (mapping) return;
  mapping = true;
  $("workspace-error").hidden = true;
  $("workspace-error").textContent = "";
  $("workspace-status").textContent = "Mapping…";
  const { robot, chain } = state.source;
  const body = { ...(robot ? { robot } : { chain }),
    samples: Number($("workspace-samples").value), voxel: Number($("workspace-voxel").value) };
  try {
    const map = await post("/v1/workspace", body);
    scene.showWorkspace(map.voxels.centers, map.voxels.manipulability_max, map.voxel);
    scene.showWorkspaceCloud($("workspace-shown").checked);
    const best = Math.max(...map.voxels.manipulability_max);
    $("workspace-status").textContent = `${map.reached.toLocaleString("en")} voxels of ${map.voxel} m reached by ${map.samples.toLocaleString("en")} samples; largest manipulability ${best.toPrecision(3)}.`;
  } catch (error) {
    $("workspace-status").textContent = "";
    showError(error, "workspace-error");
  } finally {
    mapping = false;
  }
}

// ---- trajectory ------------------------------------------------------------------------

const trajectory = { start: null, end: null, playing: false };

function markTrajectory(which) { // the current q and end-effector pose as the start or end
  trajectory[which] = { q: state.q.slice(), pose: state.poses[state.poses.length - 1] };
  $("traj-play").disabled = !(trajectory.start && trajectory.end);
  const marked = ["start", "end"].filter((name) => trajectory[name]).join(" and ");
  $("traj-status").textContent = `The ${marked} ${marked.includes(" and ") ? "are" : "is"} set.`;
}

function plotTrajectory(t, q) { // q(t): one polyline per joint, scaled to the plot
  const svg = $("traj-plot");
  const width = 400, height = 160, pad = 8;
  const values = q.flat();
  const low = Math.min(...values), high = Math.max(...values);
  const span = high - low || 1, end = t[t.length - 1] || 1;
  svg.replaceChildren();
  q[0].forEach((_, k) => {
    const line = document.createElementNS("http://www.w3.org/2000/svg", "polyline");
    line.setAttribute("points", t.map((time, i) => `${(pad + (width - 2 * pad) * time / end)
      .toFixed(1)},${(height - pad - (height - 2 * pad) * (q[i][k] - low) / span).toFixed(1)}`)
      .join(" "));
    line.setAttribute("fill", "none");
    line.setAttribute("stroke", `hsl(${(360 * k) / q[0].length}, 70%, 40%)`);
    line.setAttribute("class", "joint-line");
    svg.append(line);
  });
  svg.hidden = false;
}

async function playTrajectory() {
  if (trajectory.playing || !trajectory.start || !trajectory.end) return;
  trajectory.playing = true;
  document.body.dataset.playing = "true";
  $("traj-error").hidden = true;
  $("traj-error").textContent = "";
  const space = $("traj-space").value;
  const body = { ...state.source, space, law: $("traj-law").value,
    duration: Number($("traj-duration").value), samples: 100, q0: trajectory.start.q };
  if (space === "joint") body.q1 = trajectory.end.q;
  else Object.assign(body, { start: trajectory.start.pose, end: trajectory.end.pose });
  try {
    const path = await post("/v1/trajectory", body);
    plotTrajectory(path.t, path.q);
    const stopped = path.failure ? ` It stops at sample ${path.failure.index} `
      + `(${path.failure.reason}): ${path.failure.message}.` : "";
    const limit = path.violation ? ` ${path.violation.message}.` : " Within the limits.";
    $("traj-status").textContent = `${path.t.length} samples over `
      + `${path.t[path.t.length - 1].toFixed(2)} s.${stopped}${limit}`;
    if (path.q.length) {
      const { robot, chain } = state.source; // every sample's frames at once, then played
      const frames = await post("/v1/geometry", { ...(robot ? { robot } : { chain }),
        q: path.q, include: ["base_transforms"] });
      await animate(path.t, frames.base_transforms);
      setQ(path.q[path.q.length - 1]);
    }
  } catch (error) {
    showError(error, "traj-error");
  } finally {
    trajectory.playing = false;
    delete document.body.dataset.playing;
  }
}

function animate(t, poses) { // each sample's frames shown at its time
  return new Promise((resolve) => {
    const begun = performance.now();
    const step = (now) => {
      const elapsed = (now - begun) / 1000;
      let i = 0;
      while (i + 1 < t.length && t[i + 1] <= elapsed) i += 1;
      scene.update(poses[i]);
      if (i + 1 < t.length) requestAnimationFrame(step);
      else resolve();
    };
    requestAnimationFrame(step);
  });
}

// ---- check my answers ------------------------------------------------------------------

function checkFieldsShown() {
  const kind = $("check-kind").value;
  const show = (id, on) => {
    for (const element of [$(id), document.querySelector(`label[for="${id}"]`)]) {
      element.style.display = on ? "" : "none";
    }
  };
  show("check-frame", kind !== "link_transform");
  show("check-wrt", kind === "transform");
  show("check-link", kind === "link_transform");
  show("check-at", kind === "link_transform");
}

function fillCheckFrames() {
  const frames = state.info.frames;
  for (const [id, chosen] of [["check-frame", frames.length - 1], ["check-wrt", 0]]) {
    const menu = $(id);
    menu.replaceChildren(...frames.map((name, k) => new Option(name, String(k))));
    menu.value = String(chosen);
  }
  $("check-link").max = String(frames.length - 1);
}

// The text as pasted (the service parses MATLAB's output), or rows of numbers as JSON.
function checkValue(text) {
  const trimmed = text.trim();
  if (trimmed.startsWith("[[")) return JSON.parse(trimmed);
  return text;
}

async function checkAnswer() {
  $("check-error").hidden = true;
  $("check-error").textContent = "";
  $("check-result").replaceChildren();  // a verdict belongs to the answer it judged only
  const kind = $("check-kind").value;
  const answer = { name: kind === "jacobian" ? "J" : "T", kind, value: checkValue($("check-text").value) };
  if (kind === "link_transform") {
    answer.link = Number($("check-link").value);
    answer.at = $("check-at").value;
  } else {
    answer.frame = Number($("check-frame").value);
    if (kind === "transform") answer.wrt = Number($("check-wrt").value);
  }
  try {
    const reply = await post("/v1/check", { ...state.source, q: state.q, answers: [answer] });
    const verdict = reply.answers[0];
    const out = $("check-result");
    const head = document.createElement("p");
    head.className = `verdict ${verdict.verdict}`;
    head.textContent = verdict.verdict === "correct"
      ? `Correct: every entry within ${verdict.tolerance.toExponential(1)} (largest difference ${verdict.max_difference.toExponential(1)}).`
      : `Wrong: ${verdict.differing.length} entries differ, by up to ${verdict.max_difference.toFixed(4)}.`;
    out.append(head);
    if (verdict.verdict === "wrong") {
      const why = document.createElement("p");
      why.id = "check-diagnosis";
      why.textContent = verdict.diagnosis
        ? `The mistake (${verdict.diagnosis.code}): ${verdict.diagnosis.message}.`
        : "None of the usual mistakes explains it: recompute it step by step.";
      out.append(why);
    }
  } catch (error) {
    showError(error, "check-error");
  }
}

// ---- check my code ---------------------------------------------------------------------

const GRADE_WORDS = { correct: "right", wrong: "wrong", error: "stopped by an error",
  missing: "not handed in" };

async function gradeCode() {
  $("grade-error").hidden = true;
  $("grade-error").textContent = "";
  const out = $("grade-result");
  out.replaceChildren();
  const form = new FormData();
  for (const file of $("grade-files").files) form.append("files", file, file.name);
  try {
    const response = await fetch("/v1/grade", { method: "POST", body: form });
    const reply = await response.json();
    if (!response.ok) throw new ApiError(response.status, reply.detail);
    const head = document.createElement("p");
    head.className = `verdict ${reply.verdict}`;
    head.textContent = `Your code is ${GRADE_WORDS[reply.verdict]}.`;
    out.append(head);
    const list = document.createElement("ul");
    list.id = "grade-methods";
    for (const method of reply.methods) {
      const item = document.createElement("li");
      item.dataset.method = method.method;
      const said = method.diagnoses.map((d) => `${d.code}: ${d.message}`).join("; ");
      const shown = method.shown_on ? ` Shown by ${method.shown_on}.` : "";
      item.textContent = `${method.method}: ${GRADE_WORDS[method.verdict]}${said ? ` (${said})` : ""}.${shown}`;
      list.append(item);
    }
    out.append(list);
  } catch (error) {
    showError(error, "grade-error");
  }
}

function onHover(event) {
  const cell = event.target.closest("[data-frame]");
  scene.highlight(cell ? Number(cell.dataset.frame) : -1);
  for (const row of document.querySelectorAll("#frames tr, #jacobian th, .joint")) {
    row.classList.toggle("highlight", cell !== null && row.dataset.frame === cell.dataset.frame);
  }
}

$("robot").addEventListener("change", async () => {
  describeRobot();
  const name = $("robot").value;
  if (!name) return;
  try {
    await useSource({ robot: name });
  } catch (error) {
    showError(error, "robot-error");
    delete document.body.dataset.pending;
  }
});
$("use-chain").addEventListener("click", async () => {
  clearErrors();
  let chain;
  try {
    chain = chainFromText($("chain-format").value, $("chain-text").value);
  } catch (error) {
    showError(new ApiError(422, [{ loc: ["body", "chain"], msg: error.message }]));
    return;
  }
  try {
    await useSource({ chain });
    $("robot").value = "";
    describeRobot();
  } catch (error) {
    showError(error, "chain-error");
    delete document.body.dataset.pending;
  }
});
$("chain-file").addEventListener("change", async () => {
  const file = $("chain-file").files[0];
  if (!file) return;
  const text = await file.text();
  $("chain-text").value = text;
  const trimmed = text.trimStart();
  $("chain-format").value = /^(<\?xml[^>]*>\s*)?<mujoco/.test(trimmed) ? "mjcf"
    : trimmed.startsWith("<") ? "urdf"
    : /"rows"|^\s*[-\d.]/.test(trimmed) && !/"links"/.test(trimmed) ? "dh" : "course";
  $("use-chain").click();
});
for (const input of document.querySelectorAll('input[name="units"]')) {
  input.addEventListener("change", () => {
    state.units = document.querySelector('input[name="units"]:checked').value;
    buildJointControls();
  });
}
$("zero-q").addEventListener("click", () => setQ(state.q.map(() => 0)));
$("robot-q").addEventListener("click", () => setQ(state.info.q));
for (const id of ["frame-a", "frame-c", "jac-reference", "jac-rows"]) {
  $(id).addEventListener("change", schedule);
}
for (const button of document.querySelectorAll("[data-view]")) {
  button.addEventListener("click", () => {
    for (const other of document.querySelectorAll("[data-view]")) {
      other.setAttribute("aria-pressed", String(other === button));
    }
    scene.setView(button.dataset.view);
  });
}
$("download-report").addEventListener("click", download);
$("check-kind").addEventListener("change", checkFieldsShown);
$("ik-here").addEventListener("click", targetHere);
$("ik-solve").addEventListener("click", solveIK);
$("workspace-map").addEventListener("click", mapWorkspace);
$("traj-start").addEventListener("click", () => markTrajectory("start"));
$("traj-end").addEventListener("click", () => markTrajectory("end"));
$("traj-play").addEventListener("click", playTrajectory);
$("workspace-shown").addEventListener("change", () => scene.showWorkspaceCloud($("workspace-shown").checked));
$("ik-drag").addEventListener("change", () => {
  if ($("ik-drag").checked && !scene.target.visible) targetHere();
  scene.setDraggable($("ik-drag").checked);
});
scene.onTargetMoved = () => {
  const p = scene.target.position;
  $("ik-x").value = p.x.toFixed(4);
  $("ik-y").value = p.y.toFixed(4);
  $("ik-z").value = p.z.toFixed(4);
  solveIK();
};
window.kinematicsScene = scene; // the page's tests find the target on the screen with it
$("check-answer").addEventListener("click", checkAnswer);
$("grade-code").addEventListener("click", gradeCode);
$("results").addEventListener("mouseover", onHover);
$("joints").addEventListener("mouseover", onHover);

try {
  await loadRobots();
  await useSource({ robot: "assignment2" });
  document.body.dataset.ready = "true";
} catch (error) {
  showError(error, "robot-error");
  delete document.body.dataset.pending;
}
