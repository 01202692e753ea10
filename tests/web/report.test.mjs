// Unit tests of the presentation helpers (pkg/report.js), in Node.

import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { test } from 'node:test';
import { formatNumber, legsOf, sensorPosition, strideCsv, strideRows } from '../../pkg/report.js';

const fixture = JSON.parse(readFileSync(new URL('./fixtures/result.json', import.meta.url), 'utf8'));

test('numbers are rounded for people and missing ones shown as a dash, never NaN', () => {
  assert.equal(formatNumber(1.2345, 2), '1.23');
  assert.equal(formatNumber(0, 1), '0.0');
  assert.equal(formatNumber(null, 2), '–');
  assert.equal(formatNumber(undefined, 2), '–');
  assert.equal(formatNumber(Number.NaN, 2), '–');
});

test('legs come left first and only when present', () => {
  assert.deepEqual(legsOf(fixture).map(([leg]) => leg), ['left', 'right']);
  assert.deepEqual(legsOf({ legs: { right: fixture.legs.right } }).map(([leg]) => leg), ['right']);
  assert.deepEqual(legsOf(null), []);
});

test('the stride CSV keeps full precision, empty cells for missing values, and quotes reasons', () => {
  const result = structuredClone(fixture);
  result.legs.left.strides[0].reject_reason = 'gait initiation, "first" stride';
  const lines = strideCsv(result).trimEnd().split('\n');
  assert.equal(lines.length, 1 + strideRows(result).length);
  const first = lines[1];
  assert.ok(first.startsWith('left,1,'));
  assert.ok(first.endsWith(',false,"gait initiation, ""first"" stride"'), first);
  assert.ok(first.includes(',,'), 'a rejected stride has empty estimate cells');
  const second = lines[2].split(',');
  assert.equal(Number(second[5]), result.legs.left.strides[1].speed_mps);
});

test('the sensor position says what the strides used and what the recording’s fit says', () => {
  const fit = { sensor_to_ankle_m: 0.2712, sensor_forward_m: 0.0314, standard_error_m: [0.004, 0.0021], residual_rms_mps2: 0.03, samples: 700, strides: 30 };
  assert.equal(
    sensorPosition({ sensor_to_ankle_m: 0.2712, ankle: { source: 'data', sensor_to_ankle_m: 0.2712, sensor_forward_m: 0.0314, fit } }),
    '0.27 m above the ankle, 3 cm in front of the shank axis, from the recording (± 0.4 cm)',
  );
  assert.equal(
    sensorPosition({ sensor_to_ankle_m: 0.25, ankle: { source: 'options', sensor_to_ankle_m: 0.25, sensor_forward_m: 0, fit: { ...fit, sensor_forward_m: -0.002 } } }),
    '0.25 m above the ankle (settings); the recording’s fit, not used: 0.27 m above the ankle, on the shank axis',
  );
  assert.equal(
    sensorPosition({ sensor_to_ankle_m: 0.3, ankle: { source: 'fallback', sensor_to_ankle_m: 0.3, sensor_forward_m: 0, refused: 'only 3 strides with a foot flat' } }),
    '0.30 m above the ankle (settings): the recording does not determine it (only 3 strides with a foot flat)',
  );
  assert.equal(
    sensorPosition({ sensor_to_ankle_m: 0.25, ankle: { source: 'options', sensor_to_ankle_m: 0.25, sensor_forward_m: 0, fit: { ...fit, sensor_forward_m: -0.052 } } }),
    '0.25 m above the ankle (settings); the recording’s fit, not used: 0.27 m above the ankle, 5 cm behind the shank axis',
  );
  // A result without the report (a live analysis) still names the distance.
  assert.equal(sensorPosition({ sensor_to_ankle_m: 0.25 }), '0.25 m above the ankle (settings)');
});
