// Parses BVH and glTF/GLB files with three.js's BVHLoader and GLTFLoader in
// Node and prints what they found as JSON (one line per file); exits 1 when
// a file does not parse or has no animation.
// Usage: node load_three.mjs FILE...
import fs from 'node:fs';
import path from 'node:path';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

// three's FileLoader reports progress with the DOM's ProgressEvent, which Node lacks.
if (typeof globalThis.ProgressEvent === 'undefined') {
  globalThis.ProgressEvent = class ProgressEvent {
    constructor(type, init = {}) { this.type = type; Object.assign(this, init); }
  };
}

let failed = false;
for (const file of process.argv.slice(2)) {
  try {
    let info;
    if (file.toLowerCase().endsWith('.bvh')) {
      const result = new BVHLoader().parse(fs.readFileSync(file, 'utf8'));
      const bones = result.skeleton.bones;
      info = { file, loader: 'BVHLoader', bones: bones.length, root: bones[0].name,
               tracks: result.clip.tracks.length, duration: result.clip.duration };
      if (!bones.length || !result.clip.tracks.length) throw new Error('no bones or no tracks');
    } else {
      const data = fs.readFileSync(file);
      const buf = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
      const loader = new GLTFLoader();
      const dir = path.dirname(path.resolve(file)) + '/';
      // External .bin files: serve them from disk.
      loader.manager.setURLModifier((url) => url);
      const gltf = await new Promise((resolve, reject) => {
        if (file.toLowerCase().endsWith('.gltf')) {
          const json = JSON.parse(data.toString('utf8'));
          for (const b of json.buffers || []) {
            if (b.uri && !b.uri.startsWith('data:')) {
              b.uri = 'data:application/octet-stream;base64,' + fs.readFileSync(path.join(dir, b.uri)).toString('base64');
            }
          }
          loader.parse(JSON.stringify(json), dir, resolve, reject);
        } else {
          loader.parse(buf, dir, resolve, reject);
        }
      });
      let skinned = 0, bones = 0;
      gltf.scene.traverse((o) => { if (o.isSkinnedMesh) skinned++; if (o.isBone) bones++; });
      info = { file, loader: 'GLTFLoader', animations: gltf.animations.length,
               tracks: gltf.animations[0] ? gltf.animations[0].tracks.length : 0,
               duration: gltf.animations[0] ? gltf.animations[0].duration : 0, skinnedMeshes: skinned, bones };
      if (!gltf.animations.length) throw new Error('no animation');
    }
    console.log(JSON.stringify(info));
  } catch (e) {
    console.log(JSON.stringify({ file, error: String(e && e.message ? e.message : e) }));
    failed = true;
  }
}
process.exit(failed ? 1 : 0);
