"""world2d's hook implementations: the sensor models (imported only when registries are built)."""

from __future__ import annotations

from ethogram import hookimpl


@hookimpl
def ethogram_register_sensors(registry):
    from ethogram_world2d import sensors

    for cls in (sensors.InfraredSensor, sensors.SonarSensor, sensors.BlobCamera,
                sensors.ContactSensor, sensors.FloorSensor, sensors.GoalBearingSensor,
                sensors.OdometrySensor):
        registry.add(cls)
