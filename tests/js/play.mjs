// Play the first animation of a glTF file with three.js (GLTFLoader + AnimationMixer, headless)
// and print each node's position, quaternion (x, y, z, w), scale and world position at the given
// times as JSON.
// Usage: node tests/js/play.mjs FILE.glb T1,T2,...
import { readFileSync } from "node:fs";
import { AnimationMixer, LoopOnce, Vector3 } from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";

const [path, timesText] = process.argv.slice(2);
const bytes = readFileSync(path);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
new GLTFLoader().parse(
  buffer,
  "",
  (gltf) => {
    const mixer = new AnimationMixer(gltf.scene);
    const action = mixer.clipAction(gltf.animations[0]);
    action.setLoop(LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const nodes = [];
    gltf.scene.traverse((o) => {
      if (o.name) nodes.push(o);
    });
    const out = {};
    for (const o of nodes) out[o.name] = { position: [], quaternion: [], scale: [], world: [], vertices: [] };
    // the drawn geometry: a node's primitives are it (one) or its children that are no node (several)
    const nodeNames = new Set((gltf.parser.json.nodes || []).map((n) => n.name));
    const drawn = (o) => (o.geometry ? [o] : o.children.filter((c) => c.geometry && !nodeNames.has(c.name)));
    for (const t of timesText.split(",").map(Number)) {
      mixer.setTime(t);
      gltf.scene.updateMatrixWorld(true);
      for (const o of nodes) {
        out[o.name].position.push(o.position.toArray());
        out[o.name].quaternion.push(o.quaternion.toArray());
        out[o.name].scale.push(o.scale.toArray());
        out[o.name].world.push(o.getWorldPosition(new Vector3()).toArray());
        const vertices = [];
        for (const g of drawn(o)) {
          const p = g.geometry.attributes.position;
          for (let i = 0; i < p.count; i++) vertices.push(new Vector3().fromBufferAttribute(p, i).applyMatrix4(g.matrixWorld).toArray());
        }
        out[o.name].vertices.push(vertices);
      }
    }
    console.log(JSON.stringify(out));
  },
  (error) => {
    console.error(String(error));
    process.exit(1);
  },
);
