// A second glTF reader that plays CUBICSPLINE (Blender 3.4's importer drops the tangents):
// three.js loads the file with GLTFLoader.parse from a Buffer, an AnimationMixer plays its
// first clip, and the named node's translation, rotation (quaternion) and scale are printed at
// each frame as one JSON object. three.js evaluates CUBICSPLINE per the glTF spec
// (GLTFCubicSplineInterpolant).
// Usage: node three_gltf.mjs MODULE_DIR FILE NODE FPS FIRST_FRAME LAST_FRAME
//   (MODULE_DIR holds node_modules/three; frame f is played at f / FPS seconds)
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [moduleDir, file, nodeName, fpsText, firstText, lastText] = process.argv.slice(2);
const three = path.join(moduleDir, 'node_modules', 'three');
const THREE = await import(pathToFileURL(path.join(three, 'build', 'three.module.js')).href);
const { GLTFLoader } = await import(pathToFileURL(path.join(three, 'examples', 'jsm', 'loaders', 'GLTFLoader.js')).href);

// Node has fetch (for the embedded data: URI buffers) and TextDecoder; FileLoader also reports
// progress with the browser's ProgressEvent, which node lacks. No DOM is needed without images.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) { super(type); Object.assign(this, init); }
};
const bytes = fs.readFileSync(file);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(data, '', resolve, reject));
if (!gltf.animations.length) throw new Error(`${file}: no animation`);
const node = gltf.scene.getObjectByName(nodeName);
if (!node) throw new Error(`${file}: no node named ${nodeName}`);
const mixer = new THREE.AnimationMixer(gltf.scene);
const action = mixer.clipAction(gltf.animations[0]);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;
action.play();
// How three.js plays each track: GLTFLoader gives CUBICSPLINE tracks the spec's interpolant.
function interpolation(track) {
  if (track.createInterpolant?.isInterpolantFactoryMethodGLTFCubicSpline) return 'CUBICSPLINE';
  return { [THREE.InterpolateLinear]: 'LINEAR', [THREE.InterpolateDiscrete]: 'STEP' }[track.getInterpolation()] ?? 'other';
}
const fps = Number(fpsText), first = Number(firstText), last = Number(lastText);
const frames = [], translation = [], rotation = [], scale = [];
for (let f = first; f <= last; ++f) {
  // A LoopOnce action that finished stays disabled: reset it, so frames after the last key
  // hold the last value (clampWhenFinished) as glTF says. Before 0 the clip holds its first key.
  action.reset().play();
  mixer.setTime(Math.max(0, f / fps));
  frames.push(f);
  translation.push(node.position.toArray());
  rotation.push(node.quaternion.toArray());
  scale.push(node.scale.toArray());
}
console.log(JSON.stringify({ three: THREE.REVISION, interpolation: gltf.animations[0].tracks.map(interpolation),
                             frames, translation, rotation, scale }));
