// A short calibration: the user shows an open hand, then a fist; each is taken once the rules
// have recognised it for a second, and the two pictures (camera frame with the landmarks) are
// shown side by side, so that people see what the camera needs to see. Nothing is sent meanwhile.
const STEPS = [
  { gesture: 'OPEN_PALM', prompt: 'Show your open hand to the camera, fingers spread.' },
  { gesture: 'FIST', prompt: 'Now make a fist.' },
];
const HOLD_MS = 1000;
const GIVE_UP_MS = 15000;

export class Calibration {
  constructor(ui) {
    this.ui = ui;
    this.step = -1;
  }

  /** Whether a calibration is under way (the page then sends no commands). */
  get active() {
    return this.step >= 0;
  }

  start() {
    this.step = 0;
    this.ui.box.hidden = false;
    for (const c of this.ui.shots) {
      c.getContext('2d').clearRect(0, 0, c.width, c.height);
      c.dataset.taken = '';
    }
    this.begin(performance.now());
  }

  begin(t) {
    this.since = null;
    this.started = t;
    this.ui.prompt.textContent = STEPS[this.step].prompt;
    this.ui.box.dataset.step = STEPS[this.step].gesture;
  }

  /** One camera frame: `candidate` is what the rules see now. */
  update(t, candidate, video, overlay) {
    if (!this.active) return;
    const step = STEPS[this.step];
    if (candidate === step.gesture) {
      this.since ??= t;
    } else {
      this.since = null;
    }
    if (this.since !== null && t - this.since >= HOLD_MS) {
      const shot = this.ui.shots[this.step];
      const g = shot.getContext('2d');
      g.drawImage(video, 0, 0, shot.width, shot.height);
      g.drawImage(overlay, 0, 0, shot.width, shot.height);
      shot.dataset.taken = step.gesture;
      this.step += 1;
      if (this.step === STEPS.length) return this.finish('Done: these are your open hand and your fist as the camera sees them.');
      this.begin(t);
    } else if (t - this.started > GIVE_UP_MS) {
      this.finish(`Not recognised: ${step.prompt.toLowerCase()} More light, the hand a little further from the camera, and the palm facing it help.`);
    }
  }

  finish(message) {
    this.step = -1;
    this.ui.prompt.textContent = message;
    this.ui.box.dataset.step = '';
  }
}
