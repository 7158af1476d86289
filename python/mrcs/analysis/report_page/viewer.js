// The study report's viewer (docs/DESIGN.md section 19). mrcs.analysis.report inlines this file
// into index.html with the study's numbers (the JSON in #report-data); each image arrives from a
// data/*.js file (file:// pages may load scripts, not fetch files) as base64 of zlib-deflated
// floating-point pixels, channel by channel, each less its left neighbour and its bytes split into
// planes (they deflate better so), and is inflated here by the browser's DecompressionStream. The
// page tone-maps them itself (exposure, sRGB) and colours the error maps, so every value under the
// cursor is the EXR's (to half precision with --precision half).
"use strict";
(function () {
  const report = JSON.parse(document.getElementById("report-data").textContent);
  const arrived = {};  // data key -> the blobs its data file handed over
  const waiting = {};  // data key -> resolve of the promise loadData() returned
  const decoded = {};  // data key + "/" + layer -> Promise of its Float32Array (planar: c * W * H + pixel)

  // Called by each data/*.js file.
  function data(key, blobs) {
    arrived[key] = blobs;
    if (waiting[key]) waiting[key]();
  }

  const loading = {};  // data key -> Promise that its data file has arrived
  function loadData(path, key) {
    if (!loading[key]) loading[key] = new Promise((resolve, reject) => {
      waiting[key] = resolve;
      const script = document.createElement("script");
      script.src = path;
      script.onerror = () => reject(new Error("cannot load " + path));
      document.head.appendChild(script);
    });
    return loading[key];
  }

  async function inflate(base64) {
    const text = atob(base64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
    const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Uint8Array(await new Response(stream).arrayBuffer());
  }

  // IEEE half -> float, by table.
  let halfTable = null;
  function halves() {
    if (halfTable) return halfTable;
    halfTable = new Float32Array(65536);
    for (let h = 0; h < 65536; ++h) {
      const sign = h & 0x8000 ? -1 : 1, exponent = (h >> 10) & 0x1f, fraction = h & 0x3ff;
      halfTable[h] = exponent === 0 ? sign * fraction * Math.pow(2, -24)
        : exponent === 31 ? (fraction ? NaN : sign * Infinity)
        : sign * (1 + fraction / 1024) * Math.pow(2, exponent - 15);
    }
    return halfTable;
  }

  // A blob {data, type: "f2" | "f4" | "u1", width} as a Float32Array (study_report.blob() wrote it):
  // the byte planes put back together into words, each word the sum of the differences from the
  // start of its row (the typed array wraps around as the writer's unsigned arithmetic did).
  async function decode(blob) {
    const planes = await inflate(blob.data);
    const size = { f2: 2, f4: 4, u1: 1 }[blob.type];
    const n = planes.length / size;
    const bytes = new Uint8Array(planes.length);
    for (let b = 0; b < size; ++b) {
      const plane = planes.subarray(b * n, (b + 1) * n);
      for (let i = 0; i < n; ++i) bytes[i * size + b] = plane[i];  // little-endian, as numpy wrote them
    }
    const words = new { 1: Uint8Array, 2: Uint16Array, 4: Uint32Array }[size](bytes.buffer);
    for (let row = 0; row < n; row += blob.width)
      for (let i = row + 1; i < row + blob.width; ++i) words[i] += words[i - 1];
    if (blob.type === "f4") return new Float32Array(bytes.buffer);
    if (blob.type === "u1") return Float32Array.from(words);
    const table = halves(), out = new Float32Array(n);
    for (let i = 0; i < n; ++i) out[i] = table[words[i]];
    return out;
  }

  async function layer(item, name) {
    const id = item.key + "/" + name;
    if (!decoded[id]) decoded[id] = loadData(item.data, item.key).then(() => {
      const blob = arrived[item.key][name];
      return blob ? decode(blob) : null;
    });
    return decoded[id];
  }

  function srgb8(v) {  // as the library's to_srgb8 (src/image.cpp)
    v = Math.min(Math.max(v, 0), 1);
    v = v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055;
    return Math.round(v * 255);
  }

  const NO_VALUE = [96, 96, 96];  // a pixel without a value: an emitter, near-black, not sampled
  const UNSAMPLED = [38, 40, 48];  // a sparse reference's pixel that was not traced

  function format(v) {
    if (v === null || v === undefined || Number.isNaN(v)) return "—";
    if (v === 0) return "0";
    const a = Math.abs(v);
    return a >= 1e5 || a < 1e-3 ? v.toExponential(3) : v.toPrecision(4);
  }
  const percent = (v) => (v === null || v === undefined ? "" : (100 * v).toFixed(v < 0.01 ? 3 : 2) + "%");
  const element = (tag, props = {}, children = []) => {
    const e = Object.assign(document.createElement(tag), props);
    for (const c of children) e.append(c);
    return e;
  };

  // ------------------------------------------------------------------------------------------
  // One scene: its reference (or first run) on the left, the chosen run on the right.

  class Scene {
    constructor(index, spec) {
      this.index = index;
      this.spec = spec;
      this.imaged = spec.runs.filter((r) => r.image);  // the runs with pixels, keyed 1..9, 0, then arrows
      this.run = 0;  // index into imaged
      this.compareWith = null;  // the left pane's image: the base (null) or a run (index into imaged)
      this.mode = "image";  // of the run's pane: image, error, flip
      this.showReference = false;
      this.exposure = 0;
      this.errorTop = spec.error_top;
      this.view = null;  // {zoom, x, y}: screen = (x, y) + zoom * pixel, CSS pixels of a pane
      this.build();
    }

    build() {
      const s = this.spec;
      const root = (this.root = element("section", { className: "scene", id: "scene-" + this.index }));
      root.append(element("h2", { textContent: s.title }));
      const bar = element("div", { className: "toolbar" });
      this.exposureInput = element("input", { type: "range", min: -8, max: 8, step: 0.25, value: 0 });
      this.exposureText = element("span", { textContent: "0 EV" });
      this.exposureInput.oninput = () => this.setExposure(Number(this.exposureInput.value));
      bar.append(element("label", {}, ["exposure ", this.exposureInput, " ", this.exposureText]));
      this.modeButtons = {};
      for (const [mode, text] of [["image", "image (i)"], ["error", "relative error (e)"], ["flip", "HDR-FLIP (f)"]]) {
        const b = element("button", { textContent: text, onclick: () => this.setMode(mode) });
        this.modeButtons[mode] = b;
        bar.append(b);
      }
      this.referenceButton = element("button", { textContent: "flip to the left (r)", onclick: () => this.flipReference() });
      bar.append(this.referenceButton);
      this.topInput = element("input", { type: "range", min: -3, max: 1, step: 0.05, value: Math.log10(this.errorTop) });
      this.topInput.oninput = () => { this.errorTop = Math.pow(10, Number(this.topInput.value)); this.redraw(true); };
      if (s.base.kind === "reference") bar.append(element("label", {}, ["error scale ", this.topInput]));
      bar.append(element("button", { textContent: "fit (z)", onclick: () => this.fit() }));
      root.append(bar);

      const runsBar = element("div", { className: "runs-bar" });
      this.runButtons = this.imaged.map((r, k) => {
        const b = element("button", { textContent: (k < 10 ? ((k + 1) % 10) + ": " : "") + r.id,
                                      onclick: () => this.setRun(k) });
        runsBar.append(b);
        return b;
      });
      root.append(element("div", { className: "toolbar" }, [runsBar]));

      this.panes = [this.makePane(), this.makePane()];
      root.append(element("div", { className: "panes" }, this.panes.map((p) => p.div)));
      this.scaleBar = element("canvas", { width: 256, height: 1 });
      this.scaleText = element("span");
      this.scaleRow = element("div", { className: "scale" }, [this.scaleBar, this.scaleText]);
      root.append(this.scaleRow);
      this.readout = element("div", { className: "readout", textContent: "(move the cursor over an image)" });
      root.append(this.readout);
      root.append(this.table());
      if (this.imaged.length < s.runs.length)
        root.append(element("p", { className: "note", textContent: s.cap_note }));
      if (s.plot) root.append(element("img", { className: "plot", src: s.plot, alt: "error against seconds" }));
      root.addEventListener("mouseenter", () => activate(this));
      root.addEventListener("mousedown", () => activate(this));
    }

    makePane() {
      const canvas = element("canvas");
      const caption = element("div", { className: "caption" });
      const div = element("div", { className: "pane" }, [canvas, caption]);
      const pane = { div, canvas, caption, source: null, key: null };
      div.style.aspectRatio = this.spec.width + " / " + this.spec.height;
      div.addEventListener("wheel", (e) => {
        e.preventDefault();
        const [mx, my] = this.mouse(pane, e);
        const factor = Math.pow(2, -e.deltaY / 400);
        const v = this.view;
        const zoom = Math.min(Math.max(v.zoom * factor, 0.05), 256);
        this.view = { zoom, x: mx - (mx - v.x) * zoom / v.zoom, y: my - (my - v.y) * zoom / v.zoom };
        this.redraw(false);
      }, { passive: false });
      let drag = null;
      div.addEventListener("mousedown", (e) => { drag = [e.clientX, e.clientY, this.view.x, this.view.y]; e.preventDefault(); });
      window.addEventListener("mouseup", () => { drag = null; });
      window.addEventListener("mousemove", (e) => {
        if (!drag) return;
        this.view = { zoom: this.view.zoom, x: drag[2] + e.clientX - drag[0], y: drag[3] + e.clientY - drag[1] };
        this.redraw(false);
      });
      div.addEventListener("mousemove", (e) => this.showValues(pane, e));
      return pane;
    }

    mouse(pane, e) {
      const rect = pane.canvas.getBoundingClientRect();
      return [e.clientX - rect.left, e.clientY - rect.top];
    }

    table() {
      const s = this.spec;
      const columns = [
        ["key", "key", (r) => r.keyText, false],
        ["run", "id", (r) => r.id, false],
        ["method", "label", (r) => r.label, false],
        ["relative RMSE ± SE", "error", (r) => (r.error == null ? "" : percent(r.error) +
          (r.error_se == null ? "" : " ± " + percent(r.error_se))), true],
        ["HDR-FLIP", "hdr_flip", (r) => (r.hdr_flip == null ? "" : r.hdr_flip.toFixed(4)), true],
        ["render s", "seconds", (r) => (r.seconds == null ? "" : r.seconds.toPrecision(3)), true],
        ["total s", "total_seconds", (r) => (r.total_seconds == null ? "" : r.total_seconds.toPrecision(3)), true],
        ["shadow rays", "shadow_rays", (r) => (r.shadow_rays == null ? "" : r.shadow_rays.toLocaleString("en")), true],
        ["settings", "settings", (r) => r.settings, false],
        ["report", null, null, false],
      ];
      const rows = [];
      if (s.base.kind === "reference") rows.push(Object.assign({ reference: true, keyText: "r" }, s.base));
      s.runs.forEach((r) => {
        const k = this.imaged.indexOf(r);
        rows.push(Object.assign({ keyText: k >= 0 && k < 10 ? String((k + 1) % 10) : "", imagedIndex: k }, r));
      });
      const table = element("table", { className: "runs" });
      const head = element("tr");
      const body = element("tbody");
      this.tableRows = rows.map((r) => {
        const tr = element("tr", { className: (r.reference ? "reference" : "") + (r.imagedIndex >= 0 ? " imaged" : "") });
        for (const [, key, text, number] of columns) {
          if (key === null) {
            tr.append(element("td", {}, [element("a", { href: r.report, textContent: "JSON" })]));
            continue;
          }
          const td = element("td", { textContent: text(r), className: (number ? "number " : "") + (key === "id" ? "id" : "") +
                                                                       (key === "settings" ? " settings" : "") });
          if (key === "id" && r.imagedIndex >= 0) td.onclick = () => this.setRun(r.imagedIndex);
          tr.append(td);
        }
        tr.dataset.run = r.id;
        return { tr, row: r };
      });
      let sorted = null;
      columns.forEach(([title, key, , number], c) => {
        const th = element("th", { textContent: title });
        if (key !== null) th.onclick = () => {
          const up = !(sorted && sorted.c === c && sorted.up);
          sorted = { c, up };
          head.querySelectorAll("th").forEach((h) => h.classList.remove("sorted-up", "sorted-down"));
          th.classList.add(up ? "sorted-up" : "sorted-down");
          const value = (r) => (key === "key" ? (r.row.reference ? -1 : r.row.imagedIndex >= 0 ? r.row.imagedIndex : 1e9)
                                              : r.row[key]);
          const order = this.tableRows.slice().sort((a, b) => {
            const x = value(a), y = value(b);
            if (x == null || y == null) return (x == null) - (y == null);  // empty cells last either way
            const d = number || key === "key" ? x - y : String(x).localeCompare(String(y), "en", { numeric: true });
            return up ? d : -d;
          });
          for (const r of order) body.append(r.tr);
        };
        head.append(th);
      });
      table.append(element("thead", {}, [head]), body);
      for (const r of this.tableRows) body.append(r.tr);
      return table;
    }

    // The run shown in the right pane, and what of it.
    current() { return this.imaged[this.run]; }

    setRun(k) {
      if (k < 0 || k >= this.imaged.length) return;
      this.run = k;
      this.showReference = false;
      this.redraw(true);
    }
    setMode(mode) {
      if (this.modeButtons[mode].disabled) return;
      this.mode = mode;
      this.showReference = false;
      this.redraw(true);
    }
    flipReference() {
      this.showReference = !this.showReference;
      this.redraw(true);
    }
    setComparison(k) {  // null: the base
      if (k !== null && (k < 0 || k >= this.imaged.length)) return;
      this.compareWith = k;
      this.redraw(true);
    }
    comparison() { return this.compareWith === null ? this.spec.base : this.imaged[this.compareWith]; }
    setExposure(ev) {
      this.exposure = Math.min(Math.max(ev, -8), 8);
      this.exposureInput.value = this.exposure;
      this.exposureText.textContent = (this.exposure > 0 ? "+" : "") + this.exposure + " EV";
      this.redraw(true);
    }

    fit() {
      const rect = this.panes[0].div.getBoundingClientRect();
      const s = this.spec;
      let zoom = Math.min(rect.width / s.width, rect.height / s.height);
      if (zoom >= 1) zoom = Math.floor(zoom);  // whole screen pixels per image pixel where it fits
      this.view = { zoom, x: Math.round((rect.width - zoom * s.width) / 2), y: Math.round((rect.height - zoom * s.height) / 2) };
      this.redraw(false);
    }

    // What each pane shows: [{item, layer, caption}].
    sources() {
      const other = this.comparison(), run = this.current();
      const left = { item: other, layer: "rgb", caption: (other.kind === "reference" ? "reference: " : "") + other.id };
      if (!run) return [left, left];
      if (this.showReference) return [left, { item: other, layer: "rgb", caption: left.caption + " (r)" }];
      // A run without the chosen map (no reference, no FLIP against a sparse one) shows its image.
      const mode = (this.mode === "error" && !run.has_error_map) || (this.mode === "flip" && !run.has_flip)
        ? "image" : this.mode;
      const layerOf = { image: "rgb", error: "rel", flip: "flip" }[mode];
      const what = { image: "", error: " — relative error", flip: " — HDR-FLIP" }[mode];
      return [left, { item: run, layer: layerOf, caption: run.id + what }];
    }

    // Tone-maps or colours the panes' images again (retone) or only moves them.
    async redraw(retone) {
      this.drawing = (this.drawing || 0) + 1;
      try {
        await this.draw(retone);
      } finally {
        this.drawing -= 1;
      }
    }

    async draw(retone) {
      const serial = (this.serial = (this.serial || 0) + 1);
      const run = this.current();
      this.modeButtons.error.disabled = !run || !run.has_error_map;
      this.modeButtons.flip.disabled = !run || !run.has_flip;
      for (const [mode, b] of Object.entries(this.modeButtons)) b.classList.toggle("on", this.mode === mode && !this.showReference);
      this.referenceButton.classList.toggle("on", this.showReference);
      this.runButtons.forEach((b, k) => b.classList.toggle("on", k === this.run));
      for (const r of this.tableRows) r.tr.classList.toggle("shown", r.row.id === (run && run.id));
      const sources = this.sources();
      if (retone || !this.pictures) {
        const pictures = await Promise.all(sources.map((src) => this.picture(src)));
        if (serial !== this.serial) return;  // a newer redraw is under way
        this.pictures = pictures;
      }
      if (!this.view) this.fit();
      this.pictures.forEach((p, i) => this.paint(this.panes[i], p, sources[i]));
      this.drawScale(sources[1]);
    }

    // An offscreen canvas of a source's pixels as they are shown.
    async picture(src) {
      const s = this.spec, n = s.width * s.height;
      const values = await layer(src.item, src.layer);
      const sampled = src.layer === "rgb" && src.item.sparse ? await layer(src.item, "sampled") : null;
      const canvas = element("canvas", { width: s.width, height: s.height });
      const ctx = canvas.getContext("2d");
      const pixels = ctx.createImageData(s.width, s.height);
      const out = pixels.data;
      if (src.layer === "rgb") {
        const scale = Math.pow(2, this.exposure);
        for (let p = 0; p < n; ++p) {
          const colour = sampled && !sampled[p] ? UNSAMPLED
            : [srgb8(values[p] * scale), srgb8(values[n + p] * scale), srgb8(values[2 * n + p] * scale)];
          out.set(colour, 4 * p);
          out[4 * p + 3] = 255;
        }
      } else {
        const map = report.colormaps[src.layer === "rel" ? "error" : "flip"];
        const top = src.layer === "rel" ? this.errorTop : 1;
        for (let p = 0; p < n; ++p) {
          const v = values[p];
          out.set(Number.isNaN(v) ? NO_VALUE : map[Math.min(255, Math.max(0, Math.floor(v / top * 256)))], 4 * p);
          out[4 * p + 3] = 255;
        }
      }
      ctx.putImageData(pixels, 0, 0);
      return canvas;
    }

    paint(pane, picture, src) {
      const rect = pane.div.getBoundingClientRect(), dpr = window.devicePixelRatio || 1;
      const w = Math.round(rect.width * dpr), h = Math.round(rect.height * dpr);
      if (pane.canvas.width !== w || pane.canvas.height !== h) Object.assign(pane.canvas, { width: w, height: h });
      const ctx = pane.canvas.getContext("2d");
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.fillStyle = "#0c0d0f";
      ctx.fillRect(0, 0, w, h);
      ctx.imageSmoothingEnabled = false;
      const v = this.view;
      ctx.setTransform(dpr * v.zoom, 0, 0, dpr * v.zoom, dpr * v.x, dpr * v.y);
      ctx.drawImage(picture, 0, 0);
      pane.caption.textContent = src.caption;
    }

    drawScale(src) {
      const colourmap = { rel: "error", flip: "flip" }[src.layer];
      this.scaleRow.style.visibility = colourmap ? "visible" : "hidden";
      if (!colourmap) return;
      const ctx = this.scaleBar.getContext("2d"), bar = ctx.createImageData(256, 1);
      report.colormaps[colourmap].forEach((c, i) => { bar.data.set(c, 4 * i); bar.data[4 * i + 3] = 255; });
      ctx.putImageData(bar, 0, 0);
      this.scaleText.textContent = colourmap === "error"
        ? "relative error Σ|x − y| / Σ|y| from 0 to " + Number(this.errorTop.toPrecision(2)) + " (grey: not compared: an emitter, near-black or not sampled)"
        : "HDR-FLIP from 0 to 1";
    }

    // The values under the cursor, in the readout and its data-values (JSON, for tests).
    async showValues(pane, e) {
      const [mx, my] = this.mouse(pane, e), v = this.view, s = this.spec;
      const x = Math.floor((mx - v.x) / v.zoom), y = Math.floor((my - v.y) / v.zoom);
      if (x < 0 || y < 0 || x >= s.width || y >= s.height) return;
      const p = y * s.width + x, n = s.width * s.height, base = this.comparison(), run = this.current();
      const rgb = async (item) => {
        const values = await layer(item, "rgb");
        return [values[p], values[n + p], values[2 * n + p]];
      };
      const values = { x, y, left: base.id, base: await rgb(base) };
      if (base.sparse) values.sampled = (await layer(base, "sampled"))[p] > 0;
      if (run) {
        values.run = await rgb(run);
        if (run.has_error_map) values.relative_error = (await layer(run, "rel"))[p];
        if (run.has_flip) values.hdr_flip = (await layer(run, "flip"))[p];
      }
      const triple = (c) => c.map(format).join(" ");
      let text = "pixel (" + x + ", " + y + ")   " + base.id + ": " +
        (values.sampled === false ? "not sampled" : triple(values.base));
      if (run) {
        text += "   " + run.id + ": " + triple(values.run);
        if ("relative_error" in values) text += "   relative error " + format(values.relative_error);
        if ("hdr_flip" in values) text += "   HDR-FLIP " + format(values.hdr_flip);
      }
      this.readout.textContent = text;
      this.readout.dataset.values = JSON.stringify(values, (k, value) => (Number.isNaN(value) ? null : value));
    }
  }

  // ------------------------------------------------------------------------------------------

  const scenes = report.scenes.map((spec, i) => new Scene(i, spec));
  let active = null;
  function activate(scene) {
    if (active) active.root.classList.remove("active");
    active = scene;
    scene.root.classList.add("active");
  }
  const main = document.getElementById("scenes");
  for (const scene of scenes) main.append(scene.root);
  if (scenes.length) activate(scenes[0]);
  else main.append(element("p", { textContent: "This study has no run with an image." }));
  const plots = document.getElementById("plots");
  if (report.plots.length) plots.append(element("h2", { textContent: "Plots" }));
  for (const plot of report.plots) plots.append(element("img", { className: "plot", src: plot, alt: plot }));

  document.addEventListener("keydown", (e) => {
    if (!active || e.ctrlKey || e.metaKey || e.altKey || e.target.tagName === "INPUT") return;
    const s = active;
    const digit = /^Digit[0-9]$/.test(e.code) ? (Number(e.code.slice(5)) + 9) % 10 : null;
    if (digit !== null && e.shiftKey) s.setComparison(digit);
    else if (digit !== null) s.setRun(digit);
    else if (e.key === "c") s.setComparison(null);
    else if (e.key === "ArrowRight") s.setRun(s.run + 1);
    else if (e.key === "ArrowLeft") s.setRun(s.run - 1);
    else if (e.key === "i") s.setMode("image");
    else if (e.key === "e") s.setMode("error");
    else if (e.key === "f") s.setMode("flip");
    else if (e.key === "r") s.flipReference();
    else if (e.key === "+" || e.key === "=") s.setExposure(s.exposure + 0.5);
    else if (e.key === "-" || e.key === "_") s.setExposure(s.exposure - 0.5);
    else if (e.key === "z") s.fit();
    else return;
    e.preventDefault();
  });
  window.addEventListener("resize", () => scenes.forEach((s) => s.fit()));

  // What tests (and a console) may ask of the page.
  window.mrcsReport = {
    data,
    state: (i) => {
      const s = scenes[i], run = s.current();
      return { run: run ? run.id : null, left: s.comparison().id, mode: s.mode, showReference: s.showReference,
               exposure: s.exposure, view: s.view, caption: s.panes[1].caption.textContent, busy: s.drawing > 0 };
    },
  };
  Promise.all(scenes.map((s) => s.redraw(true)))
    .then(() => { document.body.dataset.ready = "true"; })
    .catch((e) => { console.error("report: " + e.message); });
})();
