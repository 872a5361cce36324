"""A case's run as a user asks for it, between the cases and what drives them (the campaign, the API, the
command line): run and scored (``scored``), sized before it allocates (``estimate``), a finished one reused
(``resume``), a result file checked against its case (``result_checks``), and another code's runs read and
scored as a case's (``external``). Here because each needs both a case and the runner, which lie below."""
