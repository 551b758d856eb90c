// The vggt-edge viewer (an ES module inlined in view.html by src/view/view_page.cpp): the
// point cloud, the cameras as frusta with their frame thumbnails, the ground-truth cameras
// after alignment and the trajectory, from the JSON in <script id="scene-data">.
// Axes are the reconstruction's (OpenCV: x right, y down, z forward), so the page's "up" is -y.
// It renders on demand, at most once per animation frame however many changes (slider moves,
// thumbnails decoded) asked for it, and not in a loop: an idle page costs nothing, and a
// software renderer (SwiftShader draws 2 M points in seconds) is not asked for frames no one sees.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const data = JSON.parse(document.getElementById("scene-data").textContent);
const $ = (id) => document.getElementById(id);
const pointCount = $("point-count");

// Colours pass through unchanged: the points' RGB and the thumbnails are already sRGB.
THREE.ColorManagement.enabled = false;
const ESTIMATE_COLOUR = 0x4fc3f7, GROUND_TRUTH_COLOUR = 0xffa726, ERROR_COLOUR = 0xef5350;

function decodeBase64(text) {
  const s = atob(text);
  const bytes = new Uint8Array(s.length);
  for (let i = 0; i < s.length; ++i) bytes[i] = s.charCodeAt(i);
  return bytes;
}

// Viridis at 9 stops, linearly interpolated: confidence rank 0 (least) .. 1 (most).
const VIRIDIS = [[68, 1, 84], [72, 40, 120], [62, 74, 137], [49, 104, 142], [38, 130, 142],
                 [31, 158, 137], [53, 183, 121], [109, 205, 89], [253, 231, 37]];
function viridis(t, out, o) {
  const x = Math.min(Math.max(t, 0), 1) * (VIRIDIS.length - 1), i = Math.min(Math.floor(x), VIRIDIS.length - 2);
  const f = x - i, a = VIRIDIS[i], b = VIRIDIS[i + 1];
  for (let c = 0; c < 3; ++c) out[o + c] = a[c] + (b[c] - a[c]) * f;
}

// --- the point cloud: int16 positions dequantised by the object's transform (x = centre + q * half) ---
const P = data.points;
const count = P.count;
const geometry = new THREE.BufferGeometry();
geometry.setAttribute("position", new THREE.BufferAttribute(new Int16Array(decodeBase64(P.xyz_int16).buffer), 3, true));
const rgbColours = P.rgb_uint8 ? new THREE.BufferAttribute(decodeBase64(P.rgb_uint8), 3, true) : null;
let confidenceColours = null;  // made on first use
function coloursByConfidence() {
  if (!confidenceColours) {
    // Points are in ascending confidence order: the rank is the index.
    const c = new Uint8Array(count * 3);
    for (let i = 0; i < count; ++i) viridis(count > 1 ? i / (count - 1) : 1, c, 3 * i);
    confidenceColours = new THREE.BufferAttribute(c, 3, true);
  }
  return confidenceColours;
}
const hasConfidence = Array.isArray(P.confidence_at_permille);
const pointMaterial = new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true });
const cloud = new THREE.Points(geometry, pointMaterial);
cloud.position.fromArray(P.centre);
cloud.scale.fromArray(P.half_extent);
cloud.frustumCulled = false;  // the bounding sphere of normalised attributes is not worth computing

const world = new THREE.Scene();
world.background = new THREE.Color(0x1b1d21);
world.add(cloud);

// --- cameras: frusta (image plane at depth d), thumbnails on the image plane, trajectories ---
function cameraCorners(cam, depth) {
  // Pixel corners (0,0) (W,0) (W,H) (0,H) unprojected to depth `depth`, then camera -> world.
  const R = new THREE.Matrix3().fromArray(cam.rotation).transpose();  // rotation is row-major
  const C = new THREE.Vector3().fromArray(cam.centre);
  return [[0, 0], [cam.width, 0], [cam.width, cam.height], [0, cam.height]].map(([u, v]) =>
    new THREE.Vector3((u - cam.cx) / cam.fx * depth, (v - cam.cy) / cam.fy * depth, depth).applyMatrix3(R).add(C));
}

function frustumLines(cams, depth, colour) {
  const pts = [];
  for (const cam of cams) {
    const C = new THREE.Vector3().fromArray(cam.centre), k = cameraCorners(cam, depth);
    for (let i = 0; i < 4; ++i) pts.push(C, k[i], k[i], k[(i + 1) % 4]);
  }
  return new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts),
                                new THREE.LineBasicMaterial({ color: colour }));
}

const textureLoader = new THREE.TextureLoader();
function thumbnails(cams, depth) {
  const group = new THREE.Group();
  for (const cam of cams) {
    if (!cam.thumbnail) continue;
    const k = cameraCorners(cam, depth);
    const quad = new THREE.BufferGeometry().setFromPoints(k);
    // The texture's v runs bottom-up: the image's top-left pixel corner is uv (0, 1).
    quad.setAttribute("uv", new THREE.Float32BufferAttribute([0, 1, 1, 1, 1, 0, 0, 0], 2));
    quad.setIndex([0, 1, 2, 0, 2, 3]);
    const texture = textureLoader.load(cam.thumbnail, requestRender);
    group.add(new THREE.Mesh(quad, new THREE.MeshBasicMaterial({ map: texture, side: THREE.DoubleSide })));
  }
  return group;
}

function polyline(points, colour) {
  return new THREE.Line(new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3().fromArray(p))),
                        new THREE.LineBasicMaterial({ color: colour }));
}

// Estimated and ground-truth centres of the same time stamp, joined: the alignment error.
function errorSegments(estimated, truth) {
  const pts = [];
  for (const g of truth)
    for (const e of estimated)
      if (g.stamp !== null && e.stamp !== null && Math.abs(g.stamp - e.stamp) < 1e-6)
        pts.push(new THREE.Vector3().fromArray(e.centre), new THREE.Vector3().fromArray(g.centre));
  return new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(pts),
                                new THREE.LineBasicMaterial({ color: ERROR_COLOUR }));
}

const layers = { cameras: new THREE.Group(), thumbnails: new THREE.Group(), trajectory: new THREE.Group(),
                 groundTruth: new THREE.Group() };
for (const g of Object.values(layers)) world.add(g);

function buildCameraLayers(scale) {
  for (const g of [layers.cameras, layers.thumbnails, layers.groundTruth]) {
    for (const child of [...g.children]) {
      g.remove(child);
      child.traverse((o) => { o.geometry?.dispose(); o.material?.map?.dispose(); o.material?.dispose(); });
    }
  }
  const depth = data.frustum_depth * scale;
  if (data.cameras.length) {
    layers.cameras.add(frustumLines(data.cameras, depth, ESTIMATE_COLOUR));
    layers.thumbnails.add(thumbnails(data.cameras, depth));
  }
  if (data.ground_truth.length) {
    layers.groundTruth.add(frustumLines(data.ground_truth, depth, GROUND_TRUTH_COLOUR));
    layers.groundTruth.add(errorSegments(data.cameras, data.ground_truth));
    if (data.ground_truth.length > 1) layers.groundTruth.add(polyline(data.ground_truth.map((c) => c.centre), GROUND_TRUTH_COLOUR));
  }
}
buildCameraLayers(1);
if (data.trajectory.length > 1) layers.trajectory.add(polyline(data.trajectory, 0xfff176));

// --- the view: from behind the first camera, looking at the middle of the cloud ---
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.outputColorSpace = THREE.LinearSRGBColorSpace;  // no conversion: see ColorManagement above
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(window.innerWidth, window.innerHeight);
document.body.prepend(renderer.domElement);

const size = data.view.diagonal;
const target = new THREE.Vector3().fromArray(data.view.target);
const eye = new THREE.PerspectiveCamera(60, window.innerWidth / window.innerHeight, size * 1e-4, size * 100);
let forward = new THREE.Vector3(0, 0, 1), up = new THREE.Vector3(0, -1, 0), from = target.clone();
if (data.cameras.length) {
  const R = new THREE.Matrix3().fromArray(data.cameras[0].rotation).transpose();
  forward = new THREE.Vector3(0, 0, 1).applyMatrix3(R);
  up = new THREE.Vector3(0, -1, 0).applyMatrix3(R);
  from = new THREE.Vector3().fromArray(data.cameras[0].centre);
}
eye.up.copy(up);
eye.position.copy(from).addScaledVector(forward, -0.6 * size).addScaledVector(up, 0.15 * size);
const controls = new OrbitControls(eye, renderer.domElement);
controls.target.copy(target);
controls.update();

let renderPending = false;
function requestRender() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => {
    renderPending = false;
    renderer.render(world, eye);
    pointCount.dataset.state = "ready";  // drawn at least once
  });
}
controls.addEventListener("change", requestRender);
window.addEventListener("resize", () => {
  eye.aspect = window.innerWidth / window.innerHeight;
  eye.updateProjectionMatrix();
  renderer.setSize(window.innerWidth, window.innerHeight);
  requestRender();
});

// --- the panel ---
function applyConfidence() {
  const k = Number($("confidence").value);
  const start = Math.min(count, Math.floor(k * count / 1000));
  geometry.setDrawRange(start, count - start);
  const drawn = count - start;
  pointCount.dataset.drawn = String(drawn);
  let text = drawn.toLocaleString("en") + " points drawn";
  if (drawn !== P.in_file) text += " (" + P.in_file.toLocaleString("en") + " in points.ply)";
  pointCount.textContent = text;
  $("confidence-value").textContent = !hasConfidence ? "n/a" : drawn === 0 ? "(all hidden)"
      : P.confidence_at_permille[k].toPrecision(4);
}
function applyColour() {
  const mode = $("colour").value;
  geometry.setAttribute("color", mode === "rgb" && rgbColours ? rgbColours
      : hasConfidence ? coloursByConfidence() : new THREE.BufferAttribute(new Uint8Array(count * 3).fill(220), 3, true));
  const legend = $("legend");
  if (mode === "confidence" && hasConfidence) {
    const stops = VIRIDIS.map((c, i) => "rgb(" + c.join(",") + ") " + (100 * i / (VIRIDIS.length - 1)) + "%").join(",");
    const q = P.confidence_at_permille;
    legend.innerHTML = '<div class="bar" style="background:linear-gradient(to right,' + stops + ')"></div>' +
        '<div class="ends"><span>' + q[0].toPrecision(3) + '</span><span>confidence rank</span><span>' +
        q[1000].toPrecision(3) + "</span></div>";
  } else legend.textContent = "";
}
$("colour").addEventListener("change", () => { applyColour(); requestRender(); });
$("confidence").addEventListener("input", () => { applyConfidence(); requestRender(); });
$("point-size").addEventListener("input", (e) => { pointMaterial.size = Number(e.target.value); requestRender(); });
$("camera-size").addEventListener("input", (e) => { buildCameraLayers(Number(e.target.value)); requestRender(); });
for (const [box, layer] of [["show-cameras", layers.cameras], ["show-thumbnails", layers.thumbnails],
                            ["show-trajectory", layers.trajectory], ["show-ground-truth", layers.groundTruth]])
  $(box).addEventListener("change", (e) => { layer.visible = e.target.checked; requestRender(); });

if (!rgbColours) { $("colour").value = "confidence"; $("colour").options[0].disabled = true; }
if (!hasConfidence) { $("confidence").disabled = true; $("colour").options[1].disabled = true; }
if (!data.ground_truth.length) $("show-ground-truth").disabled = true;
if (!data.cameras.length) for (const id of ["show-cameras", "show-thumbnails", "camera-size"]) $(id).disabled = true;

const notes = [];
const swatch = (c) => '<span class="swatch" style="background:#' + c.toString(16).padStart(6, "0") + '"></span>';
if (data.cameras.length) notes.push(swatch(ESTIMATE_COLOUR) + data.cameras.length + " cameras");
if (data.ground_truth.length)
  notes.push(swatch(GROUND_TRUTH_COLOUR) + data.ground_truth.length + " ground-truth cameras (Sim(3)-aligned" +
             (data.ate_rmse !== null ? ", ATE RMSE " + data.ate_rmse.toPrecision(3) + " m" : "") + ")");
if (P.count < P.in_file - P.non_finite)
  notes.push("a random " + P.count.toLocaleString("en") + " of " + (P.in_file - P.non_finite).toLocaleString("en") +
             " points (--max-points " + P.max_points + ")");
if (P.non_finite) notes.push(P.non_finite + " non-finite points left out");
notes.push("drag: orbit, right-drag: pan, wheel: zoom");
$("notes").innerHTML = notes.join("<br>");

applyColour();
applyConfidence();
requestRender();
