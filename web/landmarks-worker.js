// The landmark models off the page's main thread: MediaPipe tasks-vision's HandLandmarker and
// FaceDetector run here, on camera frames the page posts as ImageBitmaps, so that the page's
// script (its heartbeat, its buttons) keeps running while a model works. A classic worker, not a
// module one: tasks-vision loads its wasm glue with importScripts, which module workers lack, so
// its CommonJS bundle is loaded here, with `exports` for it to fill.
'use strict';

var exports = {};
importScripts('/assets/mediapipe/vision_bundle.cjs');
const { FilesetResolver, HandLandmarker, FaceDetector } = exports;

let hands = null;
let faces = null;

/** Load both models; `handModel` names the hand model file under /assets/models/. */
async function load(handModel) {
  const files = await FilesetResolver.forVisionTasks('/assets/mediapipe/wasm');
  hands = await HandLandmarker.createFromOptions(files, {
    baseOptions: { modelAssetPath: `/assets/models/${handModel}`, delegate: 'CPU' },
    runningMode: 'VIDEO', numHands: 1,
  });
  faces = await FaceDetector.createFromOptions(files, {
    baseOptions: { modelAssetPath: '/assets/models/face_detection_short_range.tflite', delegate: 'CPU' },
    runningMode: 'VIDEO',
  });
}

/** The first hand's landmarks and, unless the page takes its face elsewhere, the first face's
 * keypoints, with how long each model took (ms). */
function detect(bitmap, t, withFace) {
  const start = performance.now();
  const hand = hands.detectForVideo(bitmap, t).landmarks[0] || null;
  const handDone = performance.now();
  const face = withFace ? (faces.detectForVideo(bitmap, t).detections[0]?.keypoints || null) : null;
  const faceDone = performance.now();
  return { hand, face, handMs: handDone - start, faceMs: faceDone - handDone };
}

self.onmessage = async ({ data }) => {
  try {
    if (data.type === 'load') {
      await load(data.handModel);
      self.postMessage({ type: 'loaded' });
    } else if (data.type === 'frame') {
      const result = detect(data.bitmap, data.t, data.withFace);
      data.bitmap.close();
      self.postMessage({ type: 'landmarks', t: data.t, ...result });
    }
  } catch (e) {
    data.bitmap?.close();
    self.postMessage({ type: 'error', message: String(e?.message || e) });
  }
};
