// Inside the Face Mesh frame (face-mesh-frame.html): run MediaPipe's legacy Face Mesh on the
// camera frames the page posts (ImageBitmaps) and post back the 478 points of the face found,
// or null. Only messages from this origin are answered.
const canvas = document.createElement('canvas');
const mesh = new window.FaceMesh({ locateFile: (file) => `/assets/face_mesh/${file}` });
mesh.setOptions({ maxNumFaces: 1, refineLandmarks: true, minDetectionConfidence: 0.5, minTrackingConfidence: 0.5 });
let current = 0;
const reply = (message) => window.parent.postMessage(message, window.location.origin);
mesh.onResults((r) => {
  const face = r.multiFaceLandmarks?.[0];
  reply({ type: 'mesh', id: current, points: face ? face.map((p) => [p.x, p.y, p.z]) : null });
});
mesh.initialize().then(() => reply({ type: 'ready' }), (e) => reply({ type: 'error', message: String(e?.message || e) }));

window.addEventListener('message', async (event) => {
  if (event.origin !== window.location.origin || event.data?.type !== 'frame') return;
  const { id, bitmap } = event.data;
  canvas.width = bitmap.width;
  canvas.height = bitmap.height;
  canvas.getContext('2d').drawImage(bitmap, 0, 0);
  bitmap.close();
  current = id;
  try {
    await mesh.send({ image: canvas });
  } catch (e) {
    reply({ type: 'mesh', id, points: null, error: String(e?.message || e) });
  }
});
