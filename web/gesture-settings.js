// Per-user settings of gesture control, kept in this browser between visits (localStorage):
// hold time, head-gesture sensitivity, the hand model and the head landmark source, and speech
// (on/off, rate, language). `bind` wires them to the settings panel; `apply` passes them to a rules engine.
const KEY = 'pawlink.gestures';

/** Defaults: the rules' own (sensitivity 1 = the rules' default amplitudes). */
export const DEFAULTS = Object.freeze({
  holdMs: 300, cooldownMs: 1000, nodSensitivity: 1, shakeSensitivity: 1, headSource: 'detector', handModel: 'full',
  speak: true, rate: 0.9, lang: '',
});

function load() {
  try {
    return { ...DEFAULTS, ...JSON.parse(localStorage.getItem(KEY) || '{}') };
  } catch {
    return { ...DEFAULTS };
  }
}

export const settings = load();

export function save() {
  localStorage.setItem(KEY, JSON.stringify(settings));
}

/** Pass the settings the rules know about to a GestureEngine. */
export function apply(engine) {
  engine.set('hold_ms', settings.holdMs);
  engine.set('cooldown_ms', settings.cooldownMs);
  engine.set('nod_sensitivity', settings.nodSensitivity);
  engine.set('shake_sensitivity', settings.shakeSensitivity);
}

/** The voice languages this browser offers, for the language menu. */
function fillLanguages(select) {
  const langs = [...new Set(window.speechSynthesis?.getVoices().map((v) => v.lang) || [])].sort();
  const chosen = settings.lang;
  select.replaceChildren(new Option('Browser default', ''));
  for (const lang of langs) select.append(new Option(lang, lang));
  if (chosen && !langs.includes(chosen)) select.append(new Option(chosen, chosen));
  select.value = chosen;
}

/** Wire the panel's inputs: every change is saved and reported through `changed(key)`. */
export function bind(ui, changed) {
  const fields = [
    [ui.hold, 'holdMs', Number], [ui.nod, 'nodSensitivity', Number], [ui.shake, 'shakeSensitivity', Number],
    [ui.rate, 'rate', Number], [ui.source, 'headSource', String], [ui.handModel, 'handModel', String],
    [ui.lang, 'lang', String],
  ];
  const show = () => {
    for (const [input, key] of fields) input.value = settings[key];
    ui.speak.checked = settings.speak;
    for (const out of ui.outputs) out.textContent = settings[out.dataset.key];
  };
  for (const [input, key, parse] of fields) {
    input.addEventListener('input', () => {
      settings[key] = parse(input.value);
      save();
      show();
      changed(key);
    });
  }
  ui.speak.addEventListener('change', () => {
    settings.speak = ui.speak.checked;
    save();
    changed('speak');
  });
  ui.reset.addEventListener('click', () => {
    Object.assign(settings, DEFAULTS);
    save();
    fillLanguages(ui.lang);
    show();
    changed('all');
  });
  fillLanguages(ui.lang);
  window.speechSynthesis?.addEventListener?.('voiceschanged', () => fillLanguages(ui.lang));
  show();
}
