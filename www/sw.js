// Service worker: keeps the page, its scripts, the WASM module and the
// example recording in Cache Storage so the app opens and analyses without a
// network after the first visit (a clinic hallway often has none).
// Strategy: answer from the cache at once and refresh the cached copy in the
// background (stale-while-revalidate).
//
// Updates: a release changes CACHE. The new worker fills its own cache with
// every file (all or nothing: a failed download leaves the old version in
// charge, so an offline start never breaks), takes over at once
// (skipWaiting, clients.claim), and only then deletes the old cache; the
// page (app.js) reloads itself or offers the reload, so the new version is
// in use on the visit that found it.

/** Bump with every release that changes a file below. */
const CACHE = 'shankgait-v5';

/** Everything the app needs offline, relative to this worker's scope. */
const APP_FILES = [
  './',
  'index.html',
  'app.js',
  'app.css',
  'manifest.webmanifest',
  'icon.svg',
  'icon-192.png',
  'icon-512.png',
  'embed-example.html',
  'embed-example.js',
  'embed-example.css',
  'live.html',
  'live.js',
  'live.css',
  'patients.html',
  'patients.js',
  'patients.css',
  'filing.js',
  'examples/two-leg-walk.csv',
  'pkg/index.js',
  'pkg/worker-client.js',
  'pkg/worker.js',
  'pkg/element.js',
  'pkg/element.css',
  'pkg/charts.js',
  'pkg/decimate.js',
  'pkg/dom.js',
  'pkg/options-form.js',
  'pkg/progress.js',
  'pkg/free-living.js',
  'pkg/aggregate.js',
  'pkg/report.js',
  'pkg/mapping.js',
  'pkg/live/client.js',
  'pkg/live/devices.js',
  'pkg/live/metronome.js',
  'pkg/live/plot.js',
  'pkg/live/store.js',
  'pkg/live/tenmeter.js',
  'pkg/live/worker.js',
  'pkg/patients/store.js',
  'pkg/shankgait.js',
  'pkg/shankgait_bg.wasm',
  'pkg/vendor/uPlot.esm.js',
  'pkg/vendor/uPlot.min.css',
];

self.addEventListener('install', (event) => {
  event.waitUntil(
    caches
      .open(CACHE)
      // `reload` skips the HTTP cache, which could still hold the old version's files.
      .then((cache) => cache.addAll(APP_FILES.map((file) => new Request(new URL(file, self.registration.scope), { cache: 'reload' }))))
      .then(() => self.skipWaiting()),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    caches
      .keys()
      .then((names) => Promise.all(names.filter((name) => name !== CACHE).map((name) => caches.delete(name))))
      .then(() => self.clients.claim()),
  );
});

self.addEventListener('fetch', (event) => {
  const { request } = event;
  if (request.method !== 'GET' || new URL(request.url).origin !== self.location.origin) return;
  event.respondWith(
    caches.open(CACHE).then(async (cache) => {
      const cached = await cache.match(request, { ignoreSearch: true });
      const refresh = fetch(request)
        .then((response) => {
          if (response.ok) cache.put(request, response.clone());
          return response;
        })
        .catch((error) => {
          if (!cached) throw error;
          return cached;
        });
      if (cached) {
        event.waitUntil(refresh.catch(() => undefined));
        return cached;
      }
      return refresh;
    }),
  );
});
