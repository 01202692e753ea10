// Min/max decimation of a long trace for drawing: a plot cannot show more
// than one value per pixel column, so each column keeps the samples holding
// its smallest and largest value, in time order. The drawn line then has
// every peak and trough the full trace has (a 360 000-sample hour drawn in
// a 1 000-pixel plot keeps 2 000 samples), and zooming in recomputes the
// columns over the visible samples, down to full resolution.

/**
 * Indices of the samples of `values[first..last)` to draw in `columns`
 * pixel columns: the first and last sample, and per column the index of
 * its minimum and of its maximum, ascending and without repeats. A column
 * with missing (NaN) samples also keeps its first one, so that the line
 * breaks there as it would at full resolution. With no more samples than
 * two per column every index is kept.
 *
 * `fromColumn`..`toColumn` scans only those columns (the first and last
 * sample still kept), so that a long trace can be reduced a few columns
 * at a time and the pieces merged (`mergeIndices`) into the same list.
 * @param {ArrayLike<number>} values
 * @param {number} first
 * @param {number} last one past the last index
 * @param {number} columns
 * @param {{fromColumn?: number, toColumn?: number}} [part]
 * @returns {number[]}
 */
export function minMaxIndices(values, first, last, columns, { fromColumn = 0, toColumn = columns } = {}) {
  const count = last - first;
  if (count <= 0) return [];
  if (count <= 2 * columns) return Array.from({ length: count }, (_, k) => first + k);
  const kept = [first];
  for (let column = fromColumn; column < toColumn; column += 1) {
    const start = first + Math.floor((column * count) / columns);
    const end = first + Math.floor(((column + 1) * count) / columns);
    let low = -1;
    let high = -1;
    let missing = -1;
    for (let k = start; k < end; k += 1) {
      const value = values[k];
      if (Number.isNaN(value)) {
        if (missing < 0) missing = k;
        continue;
      }
      if (low < 0 || value < values[low]) low = k;
      if (high < 0 || value > values[high]) high = k;
    }
    for (const k of [low, high, missing].filter((k) => k >= 0).sort((a, b) => a - b)) {
      if (k > kept[kept.length - 1]) kept.push(k);
    }
  }
  if (last - 1 > kept[kept.length - 1]) kept.push(last - 1);
  return kept;
}

/**
 * The union of two ascending index lists, ascending and without repeats.
 * @param {number[]} a
 * @param {number[]} b
 * @returns {number[]}
 */
export function mergeIndices(a, b) {
  const merged = [];
  let i = 0;
  let j = 0;
  while (i < a.length || j < b.length) {
    const next = j >= b.length || (i < a.length && a[i] <= b[j]) ? a[i] : b[j];
    if (i < a.length && a[i] === next) i += 1;
    if (j < b.length && b[j] === next) j += 1;
    if (merged[merged.length - 1] !== next) merged.push(next);
  }
  return merged;
}
