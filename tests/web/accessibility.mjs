// The automated accessibility audit shared by the web tests: axe-core's
// WCAG 2.0/2.1 A and AA rules run in the page, into open shadow roots
// (<shank-gait-analyzer> attaches an open one), and any violation fails the
// test with each rule, its impact, what it asks and the offending elements.

import assert from 'node:assert/strict';
import axe from 'axe-core';

/** The rule set: WCAG 2.1 level AA (which includes 2.0 A/AA and 2.1 A). */
export const WCAG_TAGS = ['wcag2a', 'wcag2aa', 'wcag21a', 'wcag21aa'];

/**
 * Assert that `page` as it is now has no WCAG 2.1 AA violation axe-core can
 * find, and print a one-line summary labelled `label`.
 *
 * axe is injected with `page.evaluate(axe.source)`: Playwright evaluates in
 * the page's main world over the DevTools protocol, which the pages' CSP
 * (`script-src 'self'`) does not govern, where `addScriptTag` is refused.
 */
export async function expectAccessible(page, label) {
  if (!(await page.evaluate(() => typeof window.axe === 'object'))) await page.evaluate(axe.source);
  const results = await page.evaluate(
    (tags) => window.axe.run(document, { runOnly: { type: 'tag', values: tags }, resultTypes: ['violations'] }),
    WCAG_TAGS,
  );
  const { violations, passes, incomplete } = results;
  const review = incomplete.length ? ` (${incomplete.map((rule) => rule.id).join(', ')})` : '';
  console.log(`axe WCAG 2.1 AA · ${label}: ${violations.length} violations, ${passes.length} rules passed, ${incomplete.length} to review by hand${review}`);
  const report = violations
    .map(
      (v) =>
        `- ${v.id} (${v.impact}): ${v.help} [${v.helpUrl}]\n` +
        v.nodes.map((node) => `    ${JSON.stringify(node.target)}: ${node.failureSummary?.replace(/\n/g, ' ')}`).join('\n'),
    )
    .join('\n');
  assert.equal(violations.length, 0, `axe WCAG 2.1 AA violations in ${label}:\n${report}`);
  return results;
}

/** The smallest target WCAG 2.5.5 (AAA, "Target Size") asks for, CSS px. */
export const TOUCH_TARGET_PX = 44;

/**
 * Every visible interactive control of `page` (also inside open shadow
 * roots) smaller than 44 × 44 CSS px, as `{what, width, height}`, and the
 * smallest size measured. Exempt, as WCAG 2.5.5 allows: a link inside a
 * sentence or block of text ("inline": its size is set by the line of
 * text), and the browser's own controls inside a control (e.g. a number
 * input's spin buttons).
 */
export async function smallTouchTargets(page, minimum = TOUCH_TARGET_PX) {
  return page.evaluate((minimum) => {
    const SELECTOR = 'a[href], button, input:not([type=hidden]), select, textarea, summary, [role=button], [tabindex]:not([tabindex="-1"])';
    const controls = [];
    const walk = (root) => {
      controls.push(...root.querySelectorAll(SELECTOR));
      for (const element of root.querySelectorAll('*')) if (element.shadowRoot) walk(element.shadowRoot);
    };
    walk(document);
    /**
     * A link whose block (the nearest ancestor not laid out inline) holds
     * text beside it: an inline link in running text, such as a citation
     * marker after a sentence.
     */
    const inlineInText = (element) => {
      if (element.localName !== 'a' || getComputedStyle(element).display !== 'inline') return false;
      let block = element.parentElement;
      while (block.parentElement && ['inline', 'contents'].includes(getComputedStyle(block).display)) block = block.parentElement;
      return block.textContent.trim().length > element.textContent.trim().length;
    };
    const describe = (element) => {
      const text = (element.textContent || element.getAttribute('aria-label') || element.value || '').trim().replace(/\s+/g, ' ').slice(0, 40);
      const host = element.getRootNode().host;
      return `${host ? `${host.localName} › ` : ''}${element.localName}${element.id ? `#${element.id}` : ''}${element.type ? `[type=${element.type}]` : ''} “${text}”`;
    };
    const small = [];
    let smallest = null;
    for (const element of controls) {
      const box = element.getBoundingClientRect();
      const style = getComputedStyle(element);
      if (box.width === 0 || box.height === 0 || style.visibility === 'hidden') continue;
      if (inlineInText(element)) continue;
      const size = { what: describe(element), width: Math.round(box.width * 10) / 10, height: Math.round(box.height * 10) / 10 };
      if (!smallest || Math.min(size.width, size.height) < Math.min(smallest.width, smallest.height)) smallest = size;
      if (box.width < minimum - 0.01 || box.height < minimum - 0.01) small.push(size);
    }
    return { small, smallest, measured: controls.length };
  }, minimum);
}
