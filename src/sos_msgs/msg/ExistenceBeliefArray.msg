Header header
ExistenceBelief[] beliefs
