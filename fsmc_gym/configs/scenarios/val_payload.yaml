# Validation's payload case (other values than the test split's payload.yaml): 2 kg from t = 3 s.
name: val_payload
base: validation_hardware
payload:
  mass: 2.0
  time: 3.0
