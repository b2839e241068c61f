// Runs an `easecam export --format ae-jsx` script under node against a small mock of the After
// Effects scripting objects it uses (app.project.activeItem, CompItem, selectedLayers,
// property(matchName), setValueAtTime, removeKey, setInterpolationTypeAtKey,
// setTemporalEaseAtKey, KeyframeEase, ...), then prints the comp, the alerts and every
// property's keys as one JSON object.
// This is a syntax and API-shape check, not After Effects: the mock refuses calls the Scripting
// Guide does not allow (wrong key index, ease arrays of the wrong length, influence outside
// 0.1..100, a value of the wrong dimension), keeps keys sorted by time as AE does, and does
// not evaluate curves (the C++ test rebuilds AE's Bezier from the recorded speed and influence).
// Usage: node ae_mock.js SCRIPT.jsx SCENE.json   (SCENE: comp rate, layer and its properties)
'use strict';
const fs = require('fs');
const vm = require('vm');

const KeyframeInterpolationType = { LINEAR: 6612, BEZIER: 6613, HOLD: 6614 };
const types = new Set(Object.values(KeyframeInterpolationType));

class KeyframeEase {
  constructor(speed, influence) {
    if (arguments.length !== 2) throw new Error('KeyframeEase(speed, influence): both are required');
    if (!Number.isFinite(speed)) throw new Error(`KeyframeEase: speed ${speed} is not a number`);
    if (!(influence >= 0.1 && influence <= 100)) throw new Error(`KeyframeEase: influence ${influence} not in 0.1..100`);
    this.speed = speed;
    this.influence = influence;
  }
}

class Property {
  constructor(matchName, spec) {
    this.matchName = matchName;
    this.name = matchName;
    this.value = spec.value;
    this.isSpatial = !!spec.spatial;
    this.dimensionsSeparated = !!spec.separated;
    this.canVaryOverTime = true;
    this.keys = [];  // sorted by time
    for (const [time, value] of spec.keys || []) this.setValueAtTime(time, value);
  }
  get numKeys() { return this.keys.length; }
  width() { return this.isSpatial || !Array.isArray(this.value) ? 1 : this.value.length; }
  key(index) {
    if (!Number.isInteger(index) || index < 1 || index > this.keys.length)
      throw new Error(`${this.name}: key index ${index} not in 1..${this.keys.length}`);
    return this.keys[index - 1];
  }
  checkValue(v) {
    if (Array.isArray(this.value) !== Array.isArray(v) || (Array.isArray(v) && v.length !== this.value.length) ||
        [].concat(v).some((x) => !Number.isFinite(x)))
      throw new Error(`${this.name}: value ${JSON.stringify(v)} does not fit ${JSON.stringify(this.value)}`);
  }
  setValueAtTime(time, v) {
    if (!Number.isFinite(time)) throw new Error(`${this.name}: time ${time}`);
    this.checkValue(v);
    const copy = Array.isArray(v) ? v.slice() : v;
    const same = this.keys.find((k) => Math.abs(k.time - time) < 1e-9);
    if (same) { same.value = copy; return; }
    const ease = () => Array.from({ length: this.width() }, () => new KeyframeEase(0, 16.666667));
    const L = KeyframeInterpolationType.LINEAR;
    this.keys.push({ time, value: copy, inType: L, outType: L, easeIn: ease(), easeOut: ease() });
    this.keys.sort((a, b) => a.time - b.time);
  }
  // Not AE's interpolation: linear between keys, enough for the components a script does not key.
  valueAtTime(time, preExpression) {
    if (typeof preExpression !== 'boolean') throw new Error('valueAtTime(time, preExpression)');
    const ks = this.keys;
    if (!ks.length) return Array.isArray(this.value) ? this.value.slice() : this.value;
    if (time <= ks[0].time) return ks[0].value;
    if (time >= ks[ks.length - 1].time) return ks[ks.length - 1].value;
    const b = ks.findIndex((k) => k.time > time), a = ks[b - 1], u = (time - a.time) / (ks[b].time - a.time);
    const mix = (x, y) => x + (y - x) * u;
    return Array.isArray(a.value) ? a.value.map((x, i) => mix(x, ks[b].value[i])) : mix(a.value, ks[b].value);
  }
  keyTime(i) { return this.key(i).time; }
  keyValue(i) { return this.key(i).value; }
  removeKey(i) { this.key(i); this.keys.splice(i - 1, 1); }
  nearestKeyIndex(time) {
    if (!this.keys.length) throw new Error(`${this.name}: nearestKeyIndex without keys`);
    let best = 0;
    this.keys.forEach((k, i) => { if (Math.abs(k.time - time) < Math.abs(this.keys[best].time - time)) best = i; });
    return best + 1;
  }
  keyInInterpolationType(i) { return this.key(i).inType; }
  keyOutInterpolationType(i) { return this.key(i).outType; }
  keyInTemporalEase(i) { return this.key(i).easeIn.slice(); }
  keyOutTemporalEase(i) { return this.key(i).easeOut.slice(); }
  setInterpolationTypeAtKey(i, inType, outType) {
    if (!types.has(inType) || !types.has(outType)) throw new Error(`${this.name}: interpolation ${inType}, ${outType}`);
    Object.assign(this.key(i), { inType, outType });
  }
  setTemporalEaseAtKey(i, easeIn, easeOut) {
    for (const e of [easeIn, easeOut])
      if (!Array.isArray(e) || e.length !== this.width() || !e.every((x) => x instanceof KeyframeEase))
        throw new Error(`${this.name}: temporal ease needs ${this.width()} KeyframeEase per side, got ${JSON.stringify(e)}`);
    Object.assign(this.key(i), { easeIn: easeIn.slice(), easeOut: easeOut.slice() });
  }
  spatialOnly() { if (!this.isSpatial) throw new Error(`${this.name} is not spatial`); }
  setSpatialAutoBezierAtKey(i, on) { this.spatialOnly(); this.key(i).autoBezier = !!on; }
  setSpatialTangentsAtKey(i, inTangent, outTangent) {
    this.spatialOnly();
    for (const t of [inTangent, outTangent])
      if (!Array.isArray(t) || t.length !== this.value.length) throw new Error(`${this.name}: tangent ${JSON.stringify(t)}`);
    Object.assign(this.key(i), { inTangent, outTangent });
  }
}

class PropertyGroup {
  constructor(children) { this.children = children; }
  property(matchName) { return this.children[matchName] || null; }
}

class CompItem {
  constructor(spec) {
    this.frameRate = spec.frameRate;
    this.duration = spec.duration;
    this.displayStartTime = spec.displayStartTime || 0;
    this.workAreaStart = spec.workAreaStart || 0;
    this.workAreaDuration = spec.workAreaDuration || spec.duration;
    this.layers = spec.layers.map((l) => {
      const props = {};
      for (const [name, p] of Object.entries(l.properties)) props[name] = new Property(name, p);
      return { name: l.name, selected: !!l.selected, threeDLayer: !!l.threeD, transform: props,
               property(matchName) { return matchName === 'ADBE Transform Group' ? new PropertyGroup(props) : null; } };
    });
  }
  get selectedLayers() { return this.layers.filter((l) => l.selected); }
}

const [scriptPath, scenePath] = process.argv.slice(2);
const scene = JSON.parse(fs.readFileSync(scenePath, 'utf8'));
const comp = scene.comp ? new CompItem(scene.comp) : null;
const alerts = [], undo = [];
let open = 0;
const app = {
  project: { activeItem: comp },
  beginUndoGroup(name) { if (open++) throw new Error('undo groups nested'); undo.push(name); },
  endUndoGroup() { if (open-- !== 1) throw new Error('endUndoGroup without beginUndoGroup'); },
};
// In this realm (not a vm context) so the script's `instanceof Array` sees the mock's arrays.
Object.assign(globalThis, { app, CompItem, KeyframeEase, KeyframeInterpolationType, alert: (m) => alerts.push(String(m)) });
vm.runInThisContext(fs.readFileSync(scriptPath, 'utf8'), { filename: scriptPath });
if (open) throw new Error('undo group left open');
const result = { alerts, undo, comp: null, properties: {} };
if (comp) {
  result.comp = { frameRate: comp.frameRate, duration: comp.duration, displayStartTime: comp.displayStartTime,
                  workAreaStart: comp.workAreaStart, workAreaDuration: comp.workAreaDuration };
  for (const l of comp.layers)
    for (const [name, p] of Object.entries(l.transform))
      result.properties[`${l.name}/${name}`] = { value: p.value, keys: p.keys };
}
console.log(JSON.stringify(result));
