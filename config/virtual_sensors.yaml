# Virtual sensors: what the bench's own sensors would read, from the model (README, "Virtual
# sensors"; each key below is checked with file:line:column messages, as the engine file).
# Per channel: the quantity and the element it is measured at; the sensor's dynamics (ideal, a
# mounted resonance, or a Butterworth low-pass); its sensitivity and output unit; a white noise
# floor at the output (seeded: the same seed, the same noise); its range (the output clips
# there); a fixed latency (whole samples of the model's 20 kHz grid); its output rate (divides
# 20 kHz). The raw model value stays beside every output.
# The values are those of typical bench hardware, not of a particular product.
schema_version: 1
sensors:
  # A small piezoelectric (IEPE) shock accelerometer glued to the valve spring retainer:
  # 0.5 mV/g (the valve sees some 2000 g, and its seat impacts ring the sensor's resonance up to
  # 7.8 V at 1 mV/g: measured), a thick glue joint puts the mounted resonance at 8 kHz (Q 17), a
  # +-5 V output, 0.2 mV RMS broadband noise. (A resonance must lie below 0.45 x the sample
  # rate: 9 kHz on the 20 kHz grid.)
  - name: valve_accel_in_2
    quantity: valve_acceleration
    element: In.2
    dynamics: {type: resonance, natural_hz: 8000, damping_ratio: 0.03}
    sensitivity: 5.1e-5     # V per m/s^2 (0.5 mV/g)
    unit: V
    noise_rms: 0.0002
    seed: 1
    range: [-5.0, 5.0]
    output_rate_hz: 20000
  - name: valve_accel_ex_2
    quantity: valve_acceleration
    element: Ex.2
    dynamics: {type: resonance, natural_hz: 8000, damping_ratio: 0.03}
    sensitivity: 5.1e-5
    unit: V
    noise_rms: 0.0002
    seed: 2
    range: [-5.0, 5.0]
    output_rate_hz: 20000
  # A strain-gauge bridge on the In.2 pushrod with its amplifier: 2 mV/V bridge at 5 kN full
  # scale amplified to 10 V, a 2nd-order 2 kHz anti-alias filter, 100 us of conversion latency.
  - name: pushrod_force_in_2
    quantity: pushrod_force
    element: In.2
    dynamics: {type: lowpass, order: 2, corner_hz: 2000}
    sensitivity: 0.002      # V per N (10 V at 5 kN)
    unit: V
    noise_rms: 0.002
    seed: 3
    range: [-10.0, 10.0]
    latency_s: 0.0001
    output_rate_hz: 10000
  # An incremental encoder's speed at the In.2 cam, filtered (1st order, 500 Hz) and sent at
  # 1 kHz with a millisecond of latency.
  - name: cam_speed_in_2
    quantity: cam_angular_speed
    element: In.2
    dynamics: {type: lowpass, order: 1, corner_hz: 500}
    sensitivity: 1.0        # rad/s per rad/s
    unit: rad/s
    noise_rms: 0.02
    seed: 4
    range: [0.0, 200.0]
    latency_s: 0.001
    output_rate_hz: 1000
