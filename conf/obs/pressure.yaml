name: pressure
