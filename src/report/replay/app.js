"use strict";
// The replay page's program (pn-avoid, report::replay). Reads the header
// (#meta) and the packed arrays (#blob, gzip + base64; layout in html.rs),
// then draws every body at the slider's time with three.js (Z up, metres).
// `#selftest&frame=K&uav=NAME` in the address runs the browser test's
// checks and writes their result as JSON into #selftest-result.
(async function () {
  const errors = [];
  window.addEventListener("error", (e) => errors.push(String(e.message || e)));
  window.addEventListener("unhandledrejection", (e) => errors.push(String(e.reason)));
  const consoleError = console.error.bind(console);
  console.error = (...a) => { errors.push(a.map(String).join(" ")); consoleError(...a); };
  const $ = (id) => document.getElementById(id);
  try {
    await main();
  } catch (e) {
    errors.push(String(e && e.stack || e));
    $("error").style.display = "block";
    $("error").textContent = "The replay could not start: " + e;
    selftestDone({ ok: false });
  }

  function selftestDone(extra) {
    if (!location.hash.startsWith("#selftest")) return;
    const r = Object.assign({ errors }, extra);
    $("selftest-result").textContent = JSON.stringify(r);
    document.title = "selftest-done";
  }

  async function main() {
    const meta = JSON.parse($("meta").textContent);
    const b64 = $("blob").textContent.trim();
    const bytes = atob(b64);
    const packed = new Uint8Array(bytes.length);
    for (let i = 0; i < bytes.length; i++) packed[i] = bytes.charCodeAt(i);
    const stream = new Blob([packed]).stream().pipeThrough(new DecompressionStream("gzip"));
    const raw = await new Response(stream).arrayBuffer();
    const F = meta.times.length, B = meta.bodies.length, N = F * B;
    let off = 0;
    // each field: per body, differences along its frames (html.rs)
    const take = (T, bytes) => {
      const a = new T(raw, off, N);
      off += bytes * N;
      if (bytes === 2) {
        for (let b = 0; b < B; b++) for (let f = 1, i = b * F + 1; f < F; f++, i++) a[i] += a[i - 1];
      }
      return a;
    };
    const P = [take(Uint16Array, 2), take(Uint16Array, 2), take(Uint16Array, 2)];
    const [SPEED, HEADING, FPA, THETA, ETA, LOAD] = [0, 1, 2, 3, 4, 5].map(() => take(Int16Array, 2));
    const STATE = take(Uint8Array, 1);
    const NONE = -32768, ABSENT = 65535;
    const times = meta.times, t0 = times[0], t1 = times[F - 1];
    const O = meta.origin, S = meta.scale;
    $("title").textContent = meta.scene + " — " + B + " bodies, " + meta.collisions + " collision(s)";

    // scene box
    const lo = new THREE.Vector3(O[0], O[1], O[2]);
    const hi = new THREE.Vector3(O[0] + S[0] * 65534, O[1] + S[1] * 65534, O[2] + S[2] * 65534);
    const size = Math.max(hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, 1);
    const centre = lo.clone().add(hi).multiplyScalar(0.5);

    const view = $("view");
    const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(1);
    view.appendChild(renderer.domElement);
    const background = new THREE.Color(0xf4f6f8);
    const scene = new THREE.Scene();
    scene.background = background;
    const camera = new THREE.PerspectiveCamera(45, 1, size / 5000, size * 50);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(1, -2, 3);
    scene.add(sun);

    // ground grid (in the XY plane at the lowest altitude or 0) and axes
    const groundZ = Math.min(0, lo.z);
    const step = Math.pow(10, Math.floor(Math.log10(size / 4)));
    const cells = Math.max(2, Math.ceil(size * 1.4 / step));
    const grid = new THREE.GridHelper(cells * step, cells, 0x99a0aa, 0xd0d4da);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(Math.round(centre.x / step) * step, Math.round(centre.y / step) * step, groundZ);
    scene.add(grid);
    const axes = new THREE.AxesHelper(size * 0.12);
    axes.position.set(lo.x, lo.y, groundZ);
    scene.add(axes);
    $("scale").textContent = "grid " + step + " m · axes X red, Y green, Z blue";

    // bodies
    const uavs = [], obstacles = [];
    meta.bodies.forEach((b, i) => (b.kind === "uav" ? uavs : obstacles).push(i));
    const instanceOf = new Int32Array(B);
    uavs.forEach((b, k) => (instanceOf[b] = k));
    obstacles.forEach((b, k) => (instanceOf[b] = k));
    const maxUavRadius = uavs.reduce((m, b) => Math.max(m, meta.bodies[b].radius), 0);
    const uavSize = (b) => Math.max(meta.bodies[b].radius, size / 350);
    const uavMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 8, 6),
      new THREE.MeshLambertMaterial({ color: 0xffffff }), Math.max(1, uavs.length));
    uavMesh.count = uavs.length;
    uavMesh.frustumCulled = false;
    scene.add(uavMesh);
    const obsMesh = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 24, 16),
      new THREE.MeshLambertMaterial({ color: 0x9a9aa8, transparent: true, opacity: 0.35, depthWrite: false }),
      Math.max(1, obstacles.length));
    obsMesh.count = obstacles.length;
    obsMesh.frustumCulled = false;
    scene.add(obsMesh);
    const COLOURS = {
      cruise: new THREE.Color(0x1f77b4), avoid: new THREE.Color(0xff7f0e),
      saturated: new THREE.Color(0xd62728), arrived: new THREE.Color(0x2ca02c),
    };
    const modeName = (i) => meta.modes[STATE[i] & 127];
    const colourOf = (i) => {
      if (STATE[i] & 128) return COLOURS.saturated;
      const m = modeName(i);
      return m === "Avoiding" ? COLOURS.avoid : m === "Arrived" ? COLOURS.arrived : COLOURS.cruise;
    };

    // tracks: segments between consecutive kept frames, frame-major, so
    // that "so far" is a prefix (one draw range); thinned to ≤ 2 M segments
    const tstride = Math.max(1, Math.ceil((F - 1) * uavs.length / 2e6));
    const segFrames = [];
    for (let f = 0; f + tstride < F; f += tstride) segFrames.push(f);
    const tpos = new Float32Array(segFrames.length * uavs.length * 6);
    const tcol = new Float32Array(segFrames.length * uavs.length * 6);
    segFrames.forEach((f, s) => {
      uavs.forEach((b, k) => {
        const i = b * F + f, j = b * F + f + tstride, o = (s * uavs.length + k) * 6;
        if (P[0][i] === ABSENT || P[0][j] === ABSENT) return;  // zero-length
        for (let a = 0; a < 3; a++) {
          tpos[o + a] = O[a] + P[a][i] * S[a] - centre.getComponent(a);
          tpos[o + 3 + a] = O[a] + P[a][j] * S[a] - centre.getComponent(a);
        }
        const c = colourOf(i);
        tcol.set([c.r, c.g, c.b, c.r, c.g, c.b], o);
      });
    });
    const tgeo = new THREE.BufferGeometry();
    tgeo.setAttribute("position", new THREE.BufferAttribute(tpos, 3));
    tgeo.setAttribute("color", new THREE.BufferAttribute(tcol, 3));
    const trackLines = new THREE.LineSegments(tgeo,
      new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: 0.55 }));
    trackLines.position.copy(centre);  // positions are relative: float32 keeps mm at 10 km
    trackLines.frustumCulled = false;
    scene.add(trackLines);

    // encounters: a marker at the UAV's place, shown around their time
    const markers = meta.encounters.map((e) => {
      const hit = e.verdict === "collision";
      const r = Math.max(size / 120, 3 * maxUavRadius);
      const m = new THREE.Mesh(new THREE.TorusGeometry(r, r / 6, 8, 24),
        new THREE.MeshBasicMaterial({ color: hit ? 0xff0000 : 0xff00ff }));
      m.position.set(e.at[0], e.at[1], e.at[2]);
      m.visible = false;
      scene.add(m);
      return { e, m };
    });
    const markWindow = Math.max(2, 3 * (t1 - t0) / Math.max(1, F - 1));
    const events = $("events");
    events.innerHTML = "<b>" + (meta.collisions ? meta.collisions + " collision(s); " : "") +
      "closest encounters</b> (" + meta.encounters.length + " of " + meta.encounters_total + ")";
    meta.encounters.slice(0, 100).forEach((e) => {
      const d = document.createElement("div");
      if (e.verdict === "collision") d.className = "collision";
      d.textContent = "t " + e.t.toFixed(1) + " s  " + e.uav + " – " + e.other + ": clearance " +
        e.clearance.toFixed(2) + " m";
      d.onclick = () => { setTime(e.t); select(meta.bodies.findIndex((b) => b.name === e.uav)); };
      events.appendChild(d);
    });

    // time
    const slider = $("slider");
    slider.max = String(F - 1);
    let t = t0, selected = -1;
    function frameAt(time) {
      let a = 0, b = F - 1;
      if (time >= times[b]) return b;
      while (b - a > 1) { const m = (a + b) >> 1; if (times[m] <= time) a = m; else b = m; }
      return a;
    }
    const tmp = new THREE.Vector3();
    // body b's centre at `time` (interpolated between kept frames), or null
    function positionAt(b, time, out) {
      const f = frameAt(time), i = b * F + f;
      if (P[0][i] === ABSENT) return null;
      out.set(O[0] + P[0][i] * S[0], O[1] + P[1][i] * S[1], O[2] + P[2][i] * S[2]);
      if (f + 1 < F && time > times[f]) {
        const j = i + 1;
        if (P[0][j] !== ABSENT) {
          const w = (time - times[f]) / (times[f + 1] - times[f]);
          out.x += w * (P[0][j] - P[0][i]) * S[0];
          out.y += w * (P[1][j] - P[1][i]) * S[1];
          out.z += w * (P[2][j] - P[2][i]) * S[2];
        }
      }
      return out;
    }
    const mat = new THREE.Matrix4(), quat = new THREE.Quaternion(), scl = new THREE.Vector3();
    const hidden = new THREE.Matrix4().makeScale(0, 0, 0);
    function update() {
      const f = frameAt(t);
      uavs.forEach((b, k) => {
        if (!positionAt(b, t, tmp)) { uavMesh.setMatrixAt(k, hidden); return; }
        const r = uavSize(b) * (b === selected ? 2.5 : 1);
        uavMesh.setMatrixAt(k, mat.compose(tmp, quat, scl.set(r, r, r)));
        uavMesh.setColorAt(k, colourOf(b * F + f));
      });
      obstacles.forEach((b, k) => {
        if (!positionAt(b, t, tmp)) { obsMesh.setMatrixAt(k, hidden); return; }
        const r = meta.bodies[b].radius + maxUavRadius;
        obsMesh.setMatrixAt(k, mat.compose(tmp, quat, scl.set(r, r, r)));
      });
      uavMesh.instanceMatrix.needsUpdate = true;
      if (uavMesh.instanceColor) uavMesh.instanceColor.needsUpdate = true;
      obsMesh.instanceMatrix.needsUpdate = true;
      uavMesh.boundingSphere = null;
      obsMesh.boundingSphere = null;
      const done = segFrames.findIndex((s) => s + tstride > f);
      trackLines.geometry.setDrawRange(0, (done < 0 ? segFrames.length : done) * uavs.length * 2);
      trackLines.visible = $("tracks").checked;
      for (const { e, m } of markers) m.visible = Math.abs(e.t - t) <= markWindow;
      slider.value = String(f);
      $("clock").textContent = "t = " + t.toFixed(1) + " s";
      if (selected >= 0 && $("follow").checked && positionAt(selected, t, tmp)) target.copy(tmp);
      showInfo();
    }
    function setTime(time) { t = Math.min(t1, Math.max(t0, time)); update(); }
    slider.addEventListener("input", () => { t = times[Number(slider.value)]; update(); });

    // the selected body's state at the slider's time
    function showInfo() {
      const info = $("info");
      if (selected < 0) { info.textContent = "Click a UAV to see its state."; return; }
      const body = meta.bodies[selected], f = frameAt(t), i = selected * F + f;
      const rows = [["name", body.name], ["kind", body.kind], ["time", times[f].toFixed(2) + " s"]];
      if (P[0][i] === ABSENT) rows.push(["state", "not in the scene"]);
      else {
        const p = positionAt(selected, times[f], new THREE.Vector3());
        // a value with its unit, or a dash where there is none
        const v = (a, u, unit) => (a[i] === NONE ? "—" : (a[i] * u).toFixed(u < 0.01 ? 3 : 2) + unit);
        rows.push(["position", [p.x, p.y, p.z].map((x) => x.toFixed(1)).join(", ") + " m"],
          ["state", modeName(i) + (STATE[i] & 128 ? " (saturated)" : "")],
          ["speed", v(SPEED, 0.1, " m/s")], ["ψ heading", v(HEADING, 0.01, "°")],
          ["φ flight path", v(FPA, 0.01, "°")], ["θ", v(THETA, 0.01, "°")],
          ["η", v(ETA, 0.01, "°")], ["overload", v(LOAD, 0.001, " g") +
            (body.max_overload_g ? " (limit " + body.max_overload_g + " g)" : "")]);
        const m = (body.maneuvers || []).find((m) => m.start <= times[f] && (m.end === null || times[f] < m.end));
        rows.push(["threat", m ? m.threat : "—"], ["plane, side", m ? m.plane + ", " + m.side : "—"]);
      }
      info.innerHTML = "<table>" + rows.map((r) => "<tr><td>" + r[0] + "</td><td class='v'></td></tr>").join("") + "</table>";
      info.querySelectorAll("td.v").forEach((td, k) => (td.textContent = rows[k][1]));
      info.dataset.selected = body.name;
    }
    function select(b) { selected = b; update(); }

    // camera: orbit around `target`
    const target = centre.clone();
    let az = -Math.PI / 3, el = 0.6, dist = size * 1.6;
    function place() {
      camera.position.set(target.x + dist * Math.cos(el) * Math.cos(az),
        target.y + dist * Math.cos(el) * Math.sin(az), target.z + dist * Math.sin(el));
      camera.lookAt(target);
    }
    const canvas = renderer.domElement;
    let drag = null;
    canvas.addEventListener("contextmenu", (e) => e.preventDefault());
    canvas.addEventListener("pointerdown", (e) => { drag = { x: e.clientX, y: e.clientY, b: e.button, moved: 0 }; });
    window.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.moved += Math.abs(dx) + Math.abs(dy);
      drag.x = e.clientX; drag.y = e.clientY;
      if (drag.b === 0) { az -= dx * 0.006; el = Math.min(1.55, Math.max(-1.55, el + dy * 0.006)); }
      else {
        const k = dist / canvas.clientHeight;
        const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
        const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
        target.addScaledVector(right, -dx * k).addScaledVector(up, dy * k);
      }
    });
    canvas.addEventListener("pointerup", (e) => {
      if (drag && drag.moved < 4 && drag.b === 0) pick(e.clientX, e.clientY);
      drag = null;
    });
    canvas.addEventListener("wheel", (e) => { e.preventDefault(); dist *= Math.exp(e.deltaY * 0.001); }, { passive: false });
    const raycaster = new THREE.Raycaster();
    function pick(x, y) {
      const r = canvas.getBoundingClientRect();
      raycaster.setFromCamera(new THREE.Vector2((x - r.left) / r.width * 2 - 1, -((y - r.top) / r.height) * 2 + 1), camera);
      uavMesh.computeBoundingSphere();
      const hit = raycaster.intersectObject(uavMesh)[0];
      if (hit) { select(uavs[hit.instanceId]); return; }
      obsMesh.computeBoundingSphere();
      const o = raycaster.intersectObject(obsMesh)[0];
      select(o ? obstacles[o.instanceId] : -1);
    }

    // play
    let playing = false, last = 0;
    $("play").onclick = () => { playing = !playing; $("play").textContent = playing ? "❚❚ pause" : "▶ play"; last = 0; };
    function resize() {
      const w = view.clientWidth, h = view.clientHeight;
      renderer.setSize(w, h, false);
      canvas.style.width = w + "px"; canvas.style.height = h + "px";
      camera.aspect = w / Math.max(1, h);
      camera.updateProjectionMatrix();
    }
    window.addEventListener("resize", resize);
    function frame(now) {
      if (playing) {
        if (last) setTime(t + (now - last) / 1000 * Number($("speed").value));
        if (t >= t1) { playing = false; $("play").textContent = "▶ play"; }
        last = now;
      }
      place();
      renderer.render(scene, camera);
      requestAnimationFrame(frame);
    }
    resize();
    update();
    place();
    renderer.render(scene, camera);
    requestAnimationFrame(frame);
    window.replay = { setTime, select, meta };

    if (location.hash.startsWith("#selftest")) {
      const q = new URLSearchParams(location.hash.slice(1).replace(/^selftest&?/, ""));
      const k = Number(q.get("frame") || 0);
      const name = q.get("uav");
      const b = meta.bodies.findIndex((x) => x.name === name);
      // move the slider as a user would
      slider.value = String(k);
      slider.dispatchEvent(new Event("input"));
      place();
      renderer.render(scene, camera);
      const out = { ok: true, frame: k, time: times[Number(slider.value)], width: canvas.width, height: canvas.height };
      if (b >= 0 && meta.bodies[b].kind === "uav") {
        // where the page drew it: its instance's matrix
        uavMesh.getMatrixAt(instanceOf[b], mat);
        const p = new THREE.Vector3().setFromMatrixPosition(mat);
        out.drawn = [p.x, p.y, p.z];
        // click on it
        const s = p.clone().project(camera), r = canvas.getBoundingClientRect();
        const x = r.left + (s.x + 1) / 2 * r.width, y = r.top + (1 - s.y) / 2 * r.height;
        out.click = [x, y];
        canvas.dispatchEvent(new PointerEvent("pointerdown", { clientX: x, clientY: y, button: 0, bubbles: true }));
        canvas.dispatchEvent(new PointerEvent("pointerup", { clientX: x, clientY: y, button: 0, bubbles: true }));
        out.selected = $("info").dataset.selected || null;
        out.info = $("info").textContent;
      }
      // pixels that are not the background
      renderer.render(scene, camera);
      const gl = renderer.getContext();
      const px = new Uint8Array(canvas.width * canvas.height * 4);
      gl.readPixels(0, 0, canvas.width, canvas.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
      const bg = [0xf4, 0xf6, 0xf8];
      let differ = 0;
      for (let i = 0; i < px.length; i += 4) {
        if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 24) differ++;
      }
      out.non_background_pixels = differ;
      selftestDone(out);
    }
  }
})();
