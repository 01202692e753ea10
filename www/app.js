// The static page: the analyser element plus offline support. Registering the
// service worker (sw.js) makes the page and the WASM work without a network
// after the first visit, and installable on a tablet (manifest.webmanifest).
//
// Updates: each visit asks for a newer sw.js. A new version installs beside
// the old one (which keeps serving until the new one has every file), then
// takes over at once (skipWaiting + clients.claim in sw.js). This page was
// served by the old version, so it reloads itself when nothing would be
// lost, or offers the reload when a person's files or results are on screen.
//
// Each result shown can be filed under a patient (filing.js): that is the
// app's, not the embeddable element's.

import './pkg/element.js';
import { FilingPanel } from './filing.js';

const status = document.getElementById('offline-status');
const notice = document.getElementById('update-notice');
const analyzer = document.querySelector('shank-gait-analyzer');

/** A new service worker took over from the one that served this page. */
function onUpdated() {
  if (!analyzer.inUse) {
    window.location.reload();
    return;
  }
  notice.hidden = false;
  status.textContent = 'Updated — reload to use the new version';
}

async function enableOffline() {
  if (!('serviceWorker' in navigator)) return;
  // Without a controller this is the first visit: the worker claiming the
  // page then is the first install, not an update.
  if (navigator.serviceWorker.controller) {
    navigator.serviceWorker.addEventListener('controllerchange', onUpdated, { once: true });
  }
  try {
    const registration = await navigator.serviceWorker.register('sw.js');
    await navigator.serviceWorker.ready;
    status.textContent = 'Ready offline';
    // Offline (the usual hallway case) the check fails and the cached
    // version simply stays; nothing to tell the person.
    registration.update().catch(() => undefined);
  } catch (error) {
    status.textContent = `Offline use unavailable: ${error.message}`;
  }
}

notice.querySelector('button').addEventListener('click', () => window.location.reload());
const filing = new FilingPanel(document.getElementById('filing'));
analyzer.addEventListener('shankgait-result', (event) => filing.offer(event.detail));
enableOffline();
