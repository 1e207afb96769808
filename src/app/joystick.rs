//! Joystick events from gilrs into the input mapping layer. The first stick seen is used;
//! its disconnection makes the mapper hold the trimmed controls until a stick returns.

use super::input::InputMapper;

/// The joystick input: gilrs and the stick in use.
pub struct Joystick {
    gilrs: Option<gilrs::Gilrs>,
    active: Option<gilrs::GamepadId>,
    /// Why joysticks are unavailable (no udev access, …), shown in the window.
    pub unavailable: Option<String>,
}

impl Joystick {
    /// Open gilrs and use the first stick already connected, if any.
    pub fn new(mapper: &mut InputMapper) -> Self {
        match gilrs::Gilrs::new() {
            Ok(gilrs) => {
                let mut j = Joystick {
                    gilrs: Some(gilrs),
                    active: None,
                    unavailable: None,
                };
                if let Some(g) = &j.gilrs
                    && let Some((id, pad)) = g.gamepads().next()
                {
                    mapper.stick_connected(pad.name());
                    j.active = Some(id);
                }
                j
            }
            Err(e) => Joystick {
                gilrs: None,
                active: None,
                unavailable: Some(format!("joysticks unavailable: {e}")),
            },
        }
    }

    /// Name of the stick in use.
    pub fn active_name(&self) -> Option<String> {
        let (g, id) = (self.gilrs.as_ref()?, self.active?);
        Some(g.gamepad(id).name().to_string())
    }

    /// Drain pending events into the mapper.
    pub fn poll(&mut self, mapper: &mut InputMapper) {
        let Some(gilrs) = &mut self.gilrs else { return };
        while let Some(gilrs::Event { id, event, .. }) = gilrs.next_event() {
            match event {
                gilrs::EventType::Connected if self.active.is_none() || self.active == Some(id) => {
                    self.active = Some(id);
                    mapper.stick_connected(gilrs.gamepad(id).name());
                }
                gilrs::EventType::Disconnected if self.active == Some(id) => {
                    self.active = None;
                    mapper.stick_disconnected();
                }
                gilrs::EventType::AxisChanged(axis, value, _) if self.active == Some(id) => {
                    mapper.set_axis(&format!("{axis:?}"), value as f64);
                }
                _ => {}
            }
        }
    }
}
