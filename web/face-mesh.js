// The optional 478-point head source: MediaPipe's legacy Face Mesh solution
// (@mediapipe/face_mesh 0.4.1633559619, served from this origin under /assets/face_mesh/). Its
// glue code evaluates strings as code, which this page's security policy forbids, so it runs in
// a hidden frame of this origin (face-mesh-frame.html) whose policy allows it; camera frames go
// there as ImageBitmaps and the points come back by postMessage, never leaving the browser.
// It runs as a WebGL graph: fine with a GPU, a few frames a second without one, which is why
// FaceDetector's 6 keypoints are the default. `latest` gives the newest face to every camera
// frame until the next arrives.
/** A mesh result older than this is no face. */
const STALE_MS = 1000;
/** A frame the mesh has not answered within this long is given up, and the next one posted. */
const ANSWER_TIMEOUT_MS = 3000;
const LOAD_TIMEOUT_MS = 90000;

let frame = null;
let loading = null;
let busy = false;
let postedAt = 0;
let nextId = 1;
let newest = null;

function onMessage(event) {
  if (!frame || event.source !== frame.contentWindow || event.data?.type !== 'mesh') return;
  busy = false;
  const points = event.data.points && event.data.points.map(([x, y, z]) => ({ x, y, z }));
  newest = { at: performance.now(), points };
}

/** Load the solution once (resolves when its graph runs). */
export function load() {
  loading ??= new Promise((resolve, reject) => {
    frame = document.createElement('iframe');
    frame.src = '/face-mesh-frame.html';
    frame.title = 'Face Mesh (hidden)';
    frame.hidden = true;
    const timer = setTimeout(() => reject(new Error('Face Mesh did not start')), LOAD_TIMEOUT_MS);
    const started = (event) => {
      if (event.source !== frame.contentWindow) return;
      if (event.data?.type === 'ready') resolve();
      else if (event.data?.type === 'error') reject(new Error(event.data.message));
      else return;
      clearTimeout(timer);
      window.removeEventListener('message', started);
    };
    window.addEventListener('message', started);
    window.addEventListener('message', onMessage);
    document.body.append(frame);
  });
  return loading;
}

/** Post the next frame of `video` unless one is being meshed; the newest face (points with
 * x, y, z) or null. */
export function latest(video) {
  if (busy && performance.now() - postedAt > ANSWER_TIMEOUT_MS) busy = false;
  if (frame && !busy) {
    busy = true;
    postedAt = performance.now();
    const id = nextId++;
    createImageBitmap(video).then(
      (bitmap) => frame.contentWindow.postMessage({ type: 'frame', id, bitmap }, window.location.origin, [bitmap]),
      () => { busy = false; },
    );
  }
  if (!newest || performance.now() - newest.at > STALE_MS) return null;
  return newest.points;
}
