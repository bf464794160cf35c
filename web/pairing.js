// LAN mode's pairing (docs/security.md): a supervisor's browser enters, once, the six-digit
// code shown on the operator's page; the server answers with a pairing token of its own, kept
// in this browser and sent with every hello. The operator's page shows the current code.
'use strict';

(() => {
  const KEY = 'pawlink.pairing';
  const el = (id) => document.getElementById(id);

  /** The token this browser paired for, if any. */
  function token() {
    return localStorage.getItem(KEY);
  }

  let guessedSeen = 0;

  /** Show the operator the code (and how long it is valid); warn when codes were replaced
   * because too many wrong ones were tried (`guessed`, counted by the server). */
  function showCode(code, expiresInS, guessed = 0) {
    const pill = el('pairing-code');
    if (!pill) return;
    if (guessed > guessedSeen) {
      guessedSeen = guessed;
      const notice = el('notice');
      notice.hidden = false;
      notice.textContent = 'Ten wrong pairing codes were tried, so the code was replaced. If no supervisor was '
        + 'pairing just now, someone on the network may be guessing.';
    }
    pill.hidden = false;
    pill.textContent = `Pairing code ${code.slice(0, 3)} ${code.slice(3)}`;
    pill.title = `A supervisor's browser enters this code once to watch. It changes after each use and in ${Math.round(expiresInS / 60)} min.`;
  }

  /** Ask for the code; `onPaired` runs once this browser holds a pairing token. */
  function ask(onPaired) {
    localStorage.removeItem(KEY);
    const form = el('pairing-form');
    const message = el('pairing-message');
    if (!form || !form.hidden) return;
    form.hidden = false;
    el('pairing-input').focus();
    form.onsubmit = async (e) => {
      e.preventDefault();
      const code = el('pairing-input').value.replace(/\s+/g, '');
      let response;
      try {
        response = await fetch('/pair', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ code }) });
      } catch (err) {
        message.textContent = `Cannot reach the server (${err.message}).`;
        return;
      }
      if (response.ok) {
        localStorage.setItem(KEY, (await response.json()).token);
        form.hidden = true;
        message.textContent = '';
        onPaired();
      } else if (response.status === 429) {
        message.textContent = `Too many wrong codes: wait ${response.headers.get('Retry-After') || 'a few'} s and try again.`;
      } else {
        message.textContent = 'That code is wrong or has expired: look at the operator\'s page again.';
      }
    };
  }

  window.pawlinkPairing = { token, showCode, ask };
})();
