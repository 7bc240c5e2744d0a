from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.decision_batch_request import DecisionBatchRequest
from ...models.decision_batch_response import DecisionBatchResponse
from ...models.error_message import ErrorMessage
from ...models.validation_errors import ValidationErrors
from ...types import Response


def _get_kwargs(
    *,
    body: DecisionBatchRequest,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/decisions/batch",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> DecisionBatchResponse | ErrorMessage | ValidationErrors | None:
    if response.status_code == 200:
        response_200 = DecisionBatchResponse.from_dict(response.json())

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

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[DecisionBatchResponse | ErrorMessage | ValidationErrors]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: DecisionBatchRequest,
) -> Response[DecisionBatchResponse | ErrorMessage | ValidationErrors]:
    """Decide many problems in one call, each answered with its own status

     Validate and solve every item on its own; a bad item does not sink the others.

    Each result carries the status code the item would have had alone (200, 413, 422, 503,
    or 500 for an unexpected error) and either its decision (``kind`` "decision") or its
    error detail (``kind`` "error"); a solver
    that crashed on an item is a decision with status NUMERICAL_ERROR, like a lone request.
    At most ``pool_size`` items of one batch are solved at a time, so that one batch does
    not fill the waiting line; an item's time limit and hard deadline start when it is taken
    up, and its ``timings.wall`` counts from the batch's arrival. A batch therefore takes up
    to ceil(items / pool_size) times the longest item deadline. More than ``max_batch``
    items is a 413 for the whole request; a client that disconnects abandons every item.
    When an item was refused with 503 (no solver slot), the answer carries ``Retry-After``.

    Args:
        body (DecisionBatchRequest): Many decision requests; each item is validated and answered
            on its own.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[DecisionBatchResponse | ErrorMessage | ValidationErrors]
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
    body: DecisionBatchRequest,
) -> DecisionBatchResponse | ErrorMessage | ValidationErrors | None:
    """Decide many problems in one call, each answered with its own status

     Validate and solve every item on its own; a bad item does not sink the others.

    Each result carries the status code the item would have had alone (200, 413, 422, 503,
    or 500 for an unexpected error) and either its decision (``kind`` "decision") or its
    error detail (``kind`` "error"); a solver
    that crashed on an item is a decision with status NUMERICAL_ERROR, like a lone request.
    At most ``pool_size`` items of one batch are solved at a time, so that one batch does
    not fill the waiting line; an item's time limit and hard deadline start when it is taken
    up, and its ``timings.wall`` counts from the batch's arrival. A batch therefore takes up
    to ceil(items / pool_size) times the longest item deadline. More than ``max_batch``
    items is a 413 for the whole request; a client that disconnects abandons every item.
    When an item was refused with 503 (no solver slot), the answer carries ``Retry-After``.

    Args:
        body (DecisionBatchRequest): Many decision requests; each item is validated and answered
            on its own.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        DecisionBatchResponse | ErrorMessage | ValidationErrors
    """

    return sync_detailed(
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: DecisionBatchRequest,
) -> Response[DecisionBatchResponse | ErrorMessage | ValidationErrors]:
    """Decide many problems in one call, each answered with its own status

     Validate and solve every item on its own; a bad item does not sink the others.

    Each result carries the status code the item would have had alone (200, 413, 422, 503,
    or 500 for an unexpected error) and either its decision (``kind`` "decision") or its
    error detail (``kind`` "error"); a solver
    that crashed on an item is a decision with status NUMERICAL_ERROR, like a lone request.
    At most ``pool_size`` items of one batch are solved at a time, so that one batch does
    not fill the waiting line; an item's time limit and hard deadline start when it is taken
    up, and its ``timings.wall`` counts from the batch's arrival. A batch therefore takes up
    to ceil(items / pool_size) times the longest item deadline. More than ``max_batch``
    items is a 413 for the whole request; a client that disconnects abandons every item.
    When an item was refused with 503 (no solver slot), the answer carries ``Retry-After``.

    Args:
        body (DecisionBatchRequest): Many decision requests; each item is validated and answered
            on its own.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[DecisionBatchResponse | ErrorMessage | ValidationErrors]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient | Client,
    body: DecisionBatchRequest,
) -> DecisionBatchResponse | ErrorMessage | ValidationErrors | None:
    """Decide many problems in one call, each answered with its own status

     Validate and solve every item on its own; a bad item does not sink the others.

    Each result carries the status code the item would have had alone (200, 413, 422, 503,
    or 500 for an unexpected error) and either its decision (``kind`` "decision") or its
    error detail (``kind`` "error"); a solver
    that crashed on an item is a decision with status NUMERICAL_ERROR, like a lone request.
    At most ``pool_size`` items of one batch are solved at a time, so that one batch does
    not fill the waiting line; an item's time limit and hard deadline start when it is taken
    up, and its ``timings.wall`` counts from the batch's arrival. A batch therefore takes up
    to ceil(items / pool_size) times the longest item deadline. More than ``max_batch``
    items is a 413 for the whole request; a client that disconnects abandons every item.
    When an item was refused with 503 (no solver slot), the answer carries ``Retry-After``.

    Args:
        body (DecisionBatchRequest): Many decision requests; each item is validated and answered
            on its own.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        DecisionBatchResponse | ErrorMessage | ValidationErrors
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
        )
    ).parsed
