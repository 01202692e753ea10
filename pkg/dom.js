// Small DOM helpers shared by the element (./element.js) and the
// free-living view (./free-living.js).

import { formatNumber } from './report.js';

/** A new element with attributes and, optionally, its text. */
export function element(tag, attributes = {}, text) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) node.setAttribute(name, value);
  if (text != null) node.textContent = text;
  return node;
}

/** Offer `text` as a file to save. */
export function download(filename, type, text) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const link = element('a', { href: url, download: filename });
  link.click();
  setTimeout(() => URL.revokeObjectURL(url), 0);
}

/**
 * A rounded number whose exact value stays readable for tests and tools
 * (`data-value`), named by `data-field`.
 */
export function numberSpan(value, decimals, field) {
  const span = element('span', { 'data-field': field }, formatNumber(value, decimals));
  span.dataset.value = value ?? '';
  return span;
}

/**
 * Resolves in a later task, after the page has had its turn (input,
 * drawing): how long work is cut into pieces that never freeze the page.
 */
export function nextTask() {
  if (globalThis.scheduler?.yield) return globalThis.scheduler.yield();
  return new Promise((resolve) => setTimeout(resolve, 0));
}
