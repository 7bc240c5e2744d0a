from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.decision import Decision
from ...models.decision_request import DecisionRequest
from ...models.error_message import ErrorMessage
from ...models.validation_errors import ValidationErrors
from ...types import Response


def _get_kwargs(
    *,
    body: DecisionRequest,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/decisions",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Decision | ErrorMessage | ValidationErrors | None:
    if response.status_code == 200:
        response_200 = Decision.from_dict(response.json())

        return response_200

    if response.status_code == 413:
        response_413 = ErrorMessage.from_dict(response.json())

        return response_413

    if response.status_code == 415:
        response_415 = ErrorMessage.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = ValidationErrors.from_dict(response.json())

        return response_422

    if response.status_code == 500:
        response_500 = ErrorMessage.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = ErrorMessage.from_dict(response.json())

        return response_503

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[Decision | ErrorMessage | ValidationErrors]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: DecisionRequest,
) -> Response[Decision | ErrorMessage | ValidationErrors]:
    """Decide which links to delete and add, and the next central node

     Solve one decision period with the chosen method.

    A method's time limit (``options.time_limit``, capped by the server) is a status:
    FEASIBLE or NO_SOLUTION_FOUND with ``limit`` TIME. The server also enforces a hard
    deadline (time limit + margin, from the arrival of the whole body); when it passes, the
    answer is NO_SOLUTION_FOUND / TIME with nothing changed, and says where the time went.
    A client that disconnects abandons its solve (its worker is replaced, or it leaves the
    line).

    Args:
        body (DecisionRequest): A problem, a method and its options.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Decision | ErrorMessage | ValidationErrors]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient | Client,
    body: DecisionRequest,
) -> Decision | ErrorMessage | ValidationErrors | None:
    """Decide which links to delete and add, and the next central node

     Solve one decision period with the chosen method.

    A method's time limit (``options.time_limit``, capped by the server) is a status:
    FEASIBLE or NO_SOLUTION_FOUND with ``limit`` TIME. The server also enforces a hard
    deadline (time limit + margin, from the arrival of the whole body); when it passes, the
    answer is NO_SOLUTION_FOUND / TIME with nothing changed, and says where the time went.
    A client that disconnects abandons its solve (its worker is replaced, or it leaves the
    line).

    Args:
        body (DecisionRequest): A problem, a method and its options.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Decision | ErrorMessage | ValidationErrors
    """

    return sync_detailed(
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: DecisionRequest,
) -> Response[Decision | ErrorMessage | ValidationErrors]:
    """Decide which links to delete and add, and the next central node

     Solve one decision period with the chosen method.

    A method's time limit (``options.time_limit``, capped by the server) is a status:
    FEASIBLE or NO_SOLUTION_FOUND with ``limit`` TIME. The server also enforces a hard
    deadline (time limit + margin, from the arrival of the whole body); when it passes, the
    answer is NO_SOLUTION_FOUND / TIME with nothing changed, and says where the time went.
    A client that disconnects abandons its solve (its worker is replaced, or it leaves the
    line).

    Args:
        body (DecisionRequest): A problem, a method and its options.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[Decision | ErrorMessage | ValidationErrors]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient | Client,
    body: DecisionRequest,
) -> Decision | ErrorMessage | ValidationErrors | None:
    """Decide which links to delete and add, and the next central node

     Solve one decision period with the chosen method.

    A method's time limit (``options.time_limit``, capped by the server) is a status:
    FEASIBLE or NO_SOLUTION_FOUND with ``limit`` TIME. The server also enforces a hard
    deadline (time limit + margin, from the arrival of the whole body); when it passes, the
    answer is NO_SOLUTION_FOUND / TIME with nothing changed, and says where the time went.
    A client that disconnects abandons its solve (its worker is replaced, or it leaves the
    line).

    Args:
        body (DecisionRequest): A problem, a method and its options.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Decision | ErrorMessage | ValidationErrors
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
        )
    ).parsed
